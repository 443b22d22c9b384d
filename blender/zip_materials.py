"""Adds the thermal material presets (materials/*.json) to the add-on zip as
molten_blender/materials/*.json. Usage: zip_materials.py ADDON.zip MATERIALS_DIR"""
import os
import sys
import zipfile

zip_path, materials = sys.argv[1:3]
names = sorted(n for n in os.listdir(materials) if n.endswith(".json"))
if not names:
    sys.exit(f"zip_materials: no presets in {materials}")
with zipfile.ZipFile(zip_path, "a", zipfile.ZIP_DEFLATED) as z:
    for n in names:
        z.write(os.path.join(materials, n), f"molten_blender/materials/{n}")
print(f"zip_materials: {len(names)} presets into {zip_path}")
