"""The design-key reference, written from the schema (:func:`hdcad.design.schema.schema`).

Every key of every tooth profile becomes one entry: its dotted name, type, default (as a design
file writes it), supported range and meaning.  Each table of a design file gets an introduction
from :data:`TABLE_DOCS` (the tooth table one per profile, from :data:`PROFILE_DOCS`), so a new
table or profile without one is refused here, and ``tests/test_docs.py`` refuses a key without
a meaning.  :func:`reference_rst` is the reST that ``docs/reference/design-keys.rst`` includes.
"""

from __future__ import annotations

import re
from typing import NamedTuple

from hdcad.design.schema import PROFILES, Key, schema
from hdcad.design.writer import toml_value

TOOTH = "flexspline.tooth"

TABLE_DOCS = {
    "gear": "The gear pair: module and tooth counts.  The circular spline (CS) has ``z2 - z1`` "
            "more teeth than the flexspline (FS); the difference must be even and positive, "
            "since the wave generator has two lobes.  With the circular "
            "spline fixed the reduction ratio is ``z1 / (z2 - z1)``.",
    "wave_generator": "The wave generator (WG): its shape, the largest radial deformation of the "
                      "flexspline's neutral line, the kinematic model the solver uses, and the "
                      "dimensions of the WG part (hub bore, keyway or D flat, rollers, flexible "
                      "bearing).",
    "flexspline": "The flexspline body: where the neutral line sits under the teeth, the body "
                  "style (ring, cup or hat) and its dimensions.  Every length that is ``0`` is "
                  "chosen from the pitch diameter.",
    "circular_spline": "The circular spline: how its teeth are made (synthesised conjugate or "
                       "standard involute), the radial clearances of its tip and root circles, "
                       "the blend at the junctions of the conjugate branches, and the ring's "
                       "outer diameter, face width and bolt pattern.",
    "print": "Compensation for 3-D printed parts.  It changes only the meshes (STL and 3MF); "
             "STEP and DXF stay nominal, for machining.",
    "export": "Mesh export: how closely the facets of the STL and 3MF files follow the true "
              "surfaces.",
    "solver": "The sampling of the conjugate solver's sweep over the material angle.",
    "kit": "The printed kit (``hdcad build --kit``, see the printing guide): the printer's bed and "
           "build height every printed part must fit, the print settings the compensation "
           "assumes, when the flexible bearing is pressed straight into the flexspline and how "
           "thick a printed sleeve between them may be, the fit coupons, the housing's motor "
           "plate and the coupling's collar.  Only the kit reads this table; designs for "
           "machining ignore it.  The fit coupons' compensations are chosen on the command line "
           "(``--compensations``).",
    TOOTH: "The flexspline tooth.  ``profile`` chooses the tooth form; the other keys of the "
           "table depend on it (one table per form below).",
}

PROFILE_DOCS = {
    "double-circular-arc": "The double-circular-arc tooth in the tangent-point form: a concave "
                           "dedendum arc, a straight common tangent and a convex addendum arc. "
                           "Every coefficient is a multiple of the module except the angle.",
    "double-circular-arc-offsets": "The same curve family given by its arc radii and centre "
                                   "offsets in millimetres, the form found in much of the "
                                   "literature.  ``templates/dca-offsets.toml`` is an example.",
    "involute": "A standard involute flexspline tooth, the classic baseline to compare against "
                "(``templates/involute-baseline.toml``).",
}

_RST_SPECIAL = re.compile(r"([\\*`|_])")


class KeyRow(NamedTuple):
    """One key of the reference, as text."""

    dotted: str
    type: str
    default: str
    range: str
    meaning: str


def escape(text: str) -> str:
    """``text`` with reST's markup characters escaped, so that it reads as written."""
    return _RST_SPECIAL.sub(r"\\\1", text)


def _number(value: float) -> str:
    return f"{value:g}"


def key_type(spec: Key) -> str:
    """``number``, ``integer`` or ``choice``."""
    if isinstance(spec.kind, tuple):
        return "choice"
    return "integer" if spec.kind == "int" else "number"


def key_range(spec: Key) -> str:
    """The values a key accepts, in words: its choices, or its range with unit (and 0, meaning
    automatic, where the key has an automatic value)."""
    if isinstance(spec.kind, tuple):
        return " | ".join(f"``{choice}``" for choice in spec.kind)
    if spec.lo is None:
        text = "any" if spec.hi is None else f"up to {_number(spec.hi)}"
    else:
        low = "above" if spec.lo_open or spec.auto else "from"
        text = f"{low} {_number(spec.lo)}" + ("" if spec.hi is None else f" up to {_number(spec.hi)}")
    if spec.auto:
        text = "0 (automatic), or " + text
    return text + (f" {spec.unit}" if spec.unit else "")


def key_default(spec: Key, table: str, key: str, profile: str) -> str:
    """The default as a design file writes it, with its unit."""
    default = profile if (table, key) == (TOOTH, "profile") else spec.default
    unit = f" {spec.unit}" if spec.unit and not isinstance(spec.kind, tuple) else ""
    return f"``{toml_value(default)}``{unit}"


def key_rows(profile: str, table: str) -> list[KeyRow]:
    """The rows of one table of the design file with tooth profile ``profile``."""
    keys = schema(profile)[table]
    return [KeyRow(f"{table}.{key}", key_type(spec), key_default(spec, table, key, profile),
                   key_range(spec), escape(spec.doc)) for key, spec in keys.items()]


def _key_list(rows: list[KeyRow]) -> list[str]:
    """The rows as a definition list: the key, then its meaning, then type, default and range."""
    lines = [".. container:: hdcad-keys", ""]
    for row in rows:
        lines += [f"   ``{row.dotted}``", f"      {row.meaning}", "",
                  f"      *{row.type}* · default {row.default} · accepts {row.range}", ""]
    return lines


def _heading(title: str, underline: str) -> list[str]:
    return [title, underline * len(title), ""]


def table_doc(table: str) -> str:
    """The introduction of a design-file table; a table without one is an error that says where
    to write it."""
    if table not in TABLE_DOCS:
        raise KeyError(f"design table [{table}] has no introduction: add it to TABLE_DOCS in "
                       "docs/_ext/keyref.py")
    return TABLE_DOCS[table]


def profile_doc(profile: str) -> str:
    """The introduction of a tooth profile's table (an error naming where to write it if none)."""
    if profile not in PROFILE_DOCS:
        raise KeyError(f"tooth profile {profile!r} has no introduction: add it to PROFILE_DOCS in "
                       "docs/_ext/keyref.py")
    return PROFILE_DOCS[profile]


def common_tables() -> list[str]:
    """The design file's tables that every tooth profile shares, in file order."""
    return [t for t in schema(PROFILES[0]) if t != TOOTH]


def reference_rst() -> str:
    """The whole key reference: the shared tables, then the tooth table of each profile."""
    lines: list[str] = []
    for table in common_tables():
        lines += [f".. _keys-{table.replace('_', '-')}:", ""]
        lines += _heading(f"[{table}]", "-") + [table_doc(table), ""]
        lines += _key_list(key_rows(PROFILES[0], table))
    lines += [".. _keys-tooth:", ""] + _heading(f"[{TOOTH}]", "-") + [table_doc(TOOTH), ""]
    for profile in PROFILES:
        lines += [f".. _keys-tooth-{profile}:", ""]
        lines += _heading(f'profile = "{profile}"', "~") + [profile_doc(profile), ""]
        lines += _key_list(key_rows(profile, TOOTH))
    return "\n".join(lines)
