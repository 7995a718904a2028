# FreeCAD runs this file (with exec, no __file__) when the GUI starts.  Names defined here are
# not visible inside Initialize(): everything it needs is imported there.


class HarmonicDriveWorkbench(Workbench):  # noqa: F821 (Workbench is provided by FreeCAD)
    """Harmonic drive (strain wave) gears with double-circular-arc teeth and exactly conjugate
    circular-spline teeth, by hdcad."""

    import hdcad_workbench as _pkg
    MenuText = "Harmonic Drive"
    ToolTip = "Parametric harmonic drive gears: DCA flexspline, conjugate circular spline, wave generator"
    Icon = _pkg.WORKBENCH_ICON
    del _pkg

    def Initialize(self):
        from hdcad_workbench import commands
        commands.register()
        self.appendToolbar("Harmonic Drive", commands.TOOLBAR)
        self.appendMenu("Harmonic Drive", commands.MENU)

    def Activated(self):
        return

    def Deactivated(self):
        return

    def GetClassName(self):
        return "Gui::PythonWorkbench"


Gui.addWorkbench(HarmonicDriveWorkbench())  # noqa: F821
