"""Every property the add-on registers is documented in docs/blender.md, with its UI name, type and
default, and the docs list no property that does not exist (run by ctest):
  blender -b --factory-startup --python-exit-code 1 --python test_docs.py -- ADDON.zip docs/blender.md
The tables are under "### Object properties" and "### Scene properties", one row per property:
| `identifier` | UI name | type | default | meaning |"""
import sys

import bpy

TYPES = {"BOOLEAN": "bool", "INT": "int", "FLOAT": "float", "STRING": "string", "ENUM": "enum"}


def default_text(prop):
    if prop.type == "BOOLEAN":
        return "true" if prop.default else "false"
    if prop.type == "FLOAT":
        return f"{prop.default:g}"
    if prop.type == "STRING":
        return f'"{prop.default}"'
    if prop.type == "ENUM":
        return prop.default
    return str(prop.default)


def documented(text, heading):
    """{identifier: [UI name, type, default, meaning]} of the table under `heading`."""
    rows, inside = {}, False
    for line in text.splitlines():
        if line.startswith("#"):
            inside = line.strip() == heading
        elif inside and line.startswith("| `"):
            cells = [c.strip() for c in line.strip().strip("|").split("|")]
            rows[cells[0].strip("`")] = cells[1:]
    return rows


def check(group, heading, text):
    rows = documented(text, heading)
    assert rows, f"docs/blender.md has no table under '{heading}'"
    props = {p.identifier: p for p in group.bl_rna.properties if p.identifier not in ("rna_type", "name")}
    problems = []
    for ident, prop in props.items():
        row = rows.get(ident)
        if row is None:
            problems.append(f"{ident}: not documented")
            continue
        name, kind, default, meaning = (row + ["", "", "", ""])[:4]
        if name != prop.name:
            problems.append(f"{ident}: UI name '{name}', registered '{prop.name}'")
        if not kind.startswith(TYPES[prop.type]):
            problems.append(f"{ident}: type '{kind}', registered {TYPES[prop.type]}")
        if prop.type == "ENUM":
            missing = [i.identifier for i in prop.enum_items if f"`{i.identifier}`" not in kind]
            if missing and ident != "thermal_preset":  # its items are the files of materials/
                problems.append(f"{ident}: enum items {missing} not listed")
        if default.strip("`") != default_text(prop):
            problems.append(f"{ident}: default {default}, registered {default_text(prop)}")
        if len(meaning) < 10:
            problems.append(f"{ident}: no meaning given")
    problems += [f"{ident}: documented but not registered" for ident in rows if ident not in props]
    print(f"molten docs test: {heading}: {len(props)} properties, {len(rows)} rows")
    return problems


def main():
    zip_path, docs = sys.argv[sys.argv.index("--") + 1:][:2]
    bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
    bpy.ops.preferences.addon_enable(module="molten_blender")
    from molten_blender import properties
    text = open(docs).read()
    problems = check(properties.MoltenObjectSettings, "### Object properties", text)
    problems += check(properties.MoltenSceneSettings, "### Scene properties", text)
    for p in problems:
        print("molten docs test:", p)
    assert not problems, f"{len(problems)} problems in {docs}"
    print("molten docs test: OK")


main()
