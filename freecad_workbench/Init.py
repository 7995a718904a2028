# FreeCAD runs this file at start-up (GUI and freecadcmd) for the "Harmonic Drive" workbench.
# Nothing to register on the document side: the objects' proxies live in hdcad_workbench.features
# and are imported when a document that holds them is opened.
