"""The documentation (docs/, built by ``make docs``): what the generated reference must hold.

* Every design key of every tooth profile has a meaning, and the generated key reference lists
  it in its table with that meaning, its default and its range -- checked against the schema and
  against the template files read as plain TOML, so a key added without documentation fails.
* Every module of the package is on a page of the generated API reference.
* The generated reference is valid reST (docutils, warnings as errors).
* No file of the repository refers to a path outside it, and the README's links into the docs
  lead to files that exist.

The full build (``make docs``, in CI with warnings as errors) runs the figure scripts; these
tests need neither Sphinx nor the figures.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

if sys.version_info >= (3, 11):
    import tomllib
else:  # Python 3.10
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "docs" / "_ext"))

import apiref  # noqa: E402  (docs/_ext is not a package)
import keyref  # noqa: E402

from hdcad.design.schema import PROFILES, schema  # noqa: E402

ENTRY = re.compile(r"^   ``(?P<key>[\w.]+)``\n      (?P<meaning>.+)\n\n"
                   r"      \*(?P<type>\w+)\* · default (?P<default>.+?) · accepts (?P<accepts>.+)$", re.M)
TEMPLATE_PROFILES = {"default.toml": "double-circular-arc",
                     "dca-offsets.toml": "double-circular-arc-offsets",
                     "involute-baseline.toml": "involute"}


def reference_sections() -> dict[str, dict[str, dict[str, str]]]:
    """The generated key reference as ``{section title: {dotted key: fields}}``."""
    lines = keyref.reference_rst().split("\n")
    starts = [i for i in range(len(lines) - 1)
              if lines[i] and re.fullmatch(r"([-~])\1*", lines[i + 1]) and len(lines[i + 1]) >= len(lines[i])]
    out = {}
    for a, b in zip(starts, starts[1:] + [len(lines)], strict=True):
        body = "\n".join(lines[a + 2:b])
        out[lines[a]] = {m["key"]: m.groupdict() for m in ENTRY.finditer(body)}
    return out


def section_of(table: str, profile: str) -> str:
    return f'profile = "{profile}"' if table == keyref.TOOTH else f"[{table}]"


def unescape(text: str) -> str:
    return re.sub(r"\\(.)", r"\1", text)


@pytest.mark.parametrize("profile", PROFILES)
def test_every_key_has_a_meaning(profile):
    """A key's text is its documentation: at least two words, for every key of the schema."""
    undocumented = [f"{table}.{key}" for table, keys in schema(profile).items() for key, spec in keys.items()
                    if len(str(spec.doc).split()) < 2]
    assert not undocumented, f"keys without a meaning in hdcad/design/schema.py: {undocumented}"


@pytest.mark.parametrize("profile", PROFILES)
def test_reference_lists_every_key_of_the_schema(profile):
    """Each table's section lists exactly the schema's keys, in order, with their meaning."""
    sections = reference_sections()
    for table, keys in schema(profile).items():
        listed = sections[section_of(table, profile)]
        assert list(listed) == [f"{table}.{key}" for key in keys], table
        for key, spec in keys.items():
            assert unescape(listed[f"{table}.{key}"]["meaning"]) == spec.doc, f"{table}.{key}"


def flat_keys(data: dict, prefix: str = "") -> dict[str, object]:
    """``{dotted key: value}`` of a parsed TOML file."""
    out: dict[str, object] = {}
    for key, value in data.items():
        dotted = f"{prefix}.{key}" if prefix else key
        out.update(flat_keys(value, dotted) if isinstance(value, dict) else {dotted: value})
    return out


def template_ranges(text: str) -> dict[str, list[float]]:
    """``{dotted key: finite bounds}`` from a template file's ``; range [lo, hi]`` comments."""
    out, table = {}, ""
    for line in text.splitlines():
        header = re.fullmatch(r"\[([\w.]+)\]", line.strip())
        if header:
            table = header[1]
        found = re.match(r"(\w+) = .*; range [\[(](\S+), (\S+)\]", line)
        if found:
            out[f"{table}.{found[1]}"] = [float(b) for b in found.groups()[1:] if "inf" not in b]
    return out


def numbers_in(text: str) -> set[float]:
    return {float(x) for x in re.findall(r"-?\d+(?:\.\d+)?(?:e-?\d+)?", text)}


@pytest.mark.parametrize("name", sorted(TEMPLATE_PROFILES))
def test_reference_lists_every_key_of_the_template_files(name):
    """Every key that ``templates/default.toml`` (and the other two reference files) lists is in
    the reference, with the file's value as its default and the bounds of the range that the
    file's comment states."""
    text = (ROOT / "templates" / name).read_text(encoding="utf-8")
    values = flat_keys(tomllib.loads(text))
    ranges = template_ranges(text)
    assert len(values) > 40 and len(ranges) > 30      # the files are what this test assumes
    sections = reference_sections()
    for dotted, value in values.items():
        table = dotted.rsplit(".", 1)[0]
        entry = sections[section_of(table, TEMPLATE_PROFILES[name])].get(dotted)
        assert entry, f"{dotted} of templates/{name} is not in the key reference"
        literal = re.fullmatch(r"``(.+)``(?: \w+)?", entry["default"])
        assert literal, (dotted, entry["default"])
        assert tomllib.loads(f"v = {literal[1]}")["v"] == value, (
            f"{dotted}: the schema's default is {literal[1]}, templates/{name} says {value!r}; "
            "regenerate the templates (python templates/_generate.py)")
        assert set(ranges.get(dotted, [])) <= numbers_in(entry["accepts"]), (dotted, entry["accepts"])


def test_every_table_and_profile_has_an_introduction():
    for profile in PROFILES:
        for table in schema(profile):
            assert len(keyref.TABLE_DOCS.get(table, "").split()) >= 5, f"[{table}] needs TABLE_DOCS"
        assert len(keyref.PROFILE_DOCS.get(profile, "").split()) >= 5, f"{profile} needs PROFILE_DOCS"


def test_generated_reference_is_valid_rest():
    """docutils reads the key reference without a single warning."""
    docutils_core = pytest.importorskip("docutils.core", reason="docutils comes with the docs extra")
    docutils_core.publish_doctree(keyref.reference_rst(), settings_overrides={
        "report_level": 2, "halt_level": 2, "warning_stream": False})


def test_api_reference_documents_every_module():
    """Every module file of the package (not private ones) is on one of the generated pages."""
    package = ROOT / "hdcad"
    modules = set()
    for path in package.rglob("*.py"):
        rel = path.relative_to(ROOT).with_suffix("").parts
        if rel[-1] == "__init__":
            modules.add(".".join(rel[:-1]))
        elif not rel[-1].startswith("_"):
            modules.add(".".join(rel))
    text = "\n".join(apiref.page_rst(page, mods) for page, mods in apiref.pages().items())
    documented = set(re.findall(r"^\.\. (?:automodule|py:module):: (\S+)$", text, re.M))
    assert modules - documented == set(), "modules missing from the API reference"
    assert documented - modules == set(), "the API reference names modules that do not exist"


# --- nothing points outside the repository ---------------------------------------------------
OUTSIDE_DOCUMENTS = ("theory.md", "coning-and-load.md", "stack.md", "style-models.md",
                     "double-circular-arc-harmonic-drive.md")
OUTSIDE = re.compile(r"\.\./(?:\.\./)*shared\b|\bshared/(?:docs|seed)\b|/work/|"
                     + "|".join(re.escape(n) for n in OUTSIDE_DOCUMENTS))
RELATIVE = re.compile(r"(?<![\w.])((?:\.\./)+)([\w][\w./-]*)")


def repository_files() -> list[Path]:
    """The repository's files (tracked, and new ones not ignored) as git lists them."""
    listed = subprocess.run(["git", "ls-files", "--cached", "--others", "--exclude-standard"], cwd=ROOT,
                            capture_output=True, text=True)
    if listed.returncode != 0:
        pytest.skip("not a git checkout: " + listed.stderr.strip())
    return [ROOT / line for line in listed.stdout.splitlines() if (ROOT / line).is_file()]


def test_no_file_refers_to_a_path_outside_the_repository():
    """No file names the project's notes outside the repository, an absolute work path, or a
    ``../`` path that leaves the repository to something that exists there."""
    inside = {p.name for p in repository_files()}
    offenders = []
    for path in repository_files():
        if path == Path(__file__).resolve():
            continue
        try:
            text = path.read_text(encoding="utf-8")
        except (UnicodeDecodeError, OSError):
            continue
        for number, line in enumerate(text.splitlines(), 1):
            hits = [m[0] for m in OUTSIDE.finditer(line) if m[0] not in inside]
            for up, rest in RELATIVE.findall(line):
                for base in (ROOT, path.parent):
                    target = (base / up / rest).resolve()
                    if not target.is_relative_to(ROOT) and target.exists():
                        hits.append(up + rest)
            if hits:
                offenders.append(f"{path.relative_to(ROOT)}:{number}: {', '.join(sorted(set(hits)))}")
    assert not offenders, "files that refer to paths outside the repository:\n" + "\n".join(offenders)


def test_readme_links_into_the_docs_exist():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    links = re.findall(r"\]\(((?:docs/)[^)#\s]+)", readme)
    assert len(links) >= 5, "the README links into the documentation"
    missing = [link for link in links if not (ROOT / link).is_file()]
    assert not missing, f"README links to missing files: {missing}"


def test_readme_comments_are_closed_and_headings_unique():
    """Every ``<!--`` of the README is closed by a ``-->`` and no ``-->`` stands alone (a pasted
    editing note), and no two sections have the same heading."""
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert readme.count("<!--") == readme.count("-->")
    assert re.sub(r"<!--.*?-->", "", readme, flags=re.S).count("-->") == 0
    headings = re.findall(r"^#+ (.+)$", readme, flags=re.M)
    repeated = sorted({h for h in headings if headings.count(h) > 1})
    assert not repeated, f"headings used twice: {repeated}"
