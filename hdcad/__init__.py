"""hdcad: double-circular-arc harmonic drive teeth, their exact conjugates, and CAD solids.

The solver (profiles, kinematics, conjugate roots, synthesis) needs only numpy and scipy::

    import hdcad
    sol = hdcad.solve(hdcad.default_design())
    sol.zones["engagement"], sol.gap_deg
"""

from .design import Design, default_design, design_from_dict, load_design
from .errors import DesignError
from .solver import Solution, solve

__all__ = ["Design", "DesignError", "Solution", "default_design", "design_from_dict",
           "load_design", "solve"]
__version__ = "0.1.0"
