"""hdcad's FreeCAD workbench "Harmonic Drive": parametric flexspline, circular spline and wave
generator objects built by hdcad's solver (numpy/scipy) with FreeCAD's own Part module.

Document side (works in ``freecadcmd``): :mod:`.features` (objects, make/load/export, check);
design keys as properties: :mod:`.properties`; GUI commands: :mod:`.commands`.
"""

import os

ICONS = os.path.join(os.path.dirname(__file__), "resources", "icons")
WORKBENCH_ICON = os.path.join(ICONS, "HarmonicDrive.svg")
