"""Exceptions raised for bad designs and bad input.

Every error names the design key it is about (``key``, a dotted TOML path such as
``flexspline.tooth.rho_a``) so that the command line can print one clear line and exit with
code 2.
"""

from __future__ import annotations


class DesignError(ValueError):
    """A design parameter is missing, out of range, or describes impossible geometry.

    Parameters
    ----------
    key:
        Dotted design-file key the problem is about (``"gear.z_circ"``), or ``""`` when the
        problem is with the file as a whole.
    message:
        What is wrong and which limit applies, e.g. ``"must be greater than z_flex = 160"``.
    """

    def __init__(self, key: str, message: str):
        self.key = key
        self.message = message
        # "gear.z_circ = 161 must be ...": a message that starts with the value reads on from the key
        sep = " " if message.startswith("= ") else ": "
        super().__init__(f"{key}{sep}{message}" if key else message)
