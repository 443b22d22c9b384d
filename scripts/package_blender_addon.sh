#!/usr/bin/env bash
# Packages the Blender add-on (blender/molten_blender) with the built Python module inside into an
# installable zip (Blender: Edit > Preferences > Add-ons > Install...).
# Usage: scripts/package_blender_addon.sh [MODULE.so] [OUT.zip] [PLUGIN.so]
#   defaults: build/python/molten*.so, build/molten_blender.zip and build/libmolten_vdb.so (the
#   OpenVDB plug-in the module opens from its own folder; left out where the build has none)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
module="${1:-$(ls "$root"/build/python/molten*.so 2>/dev/null | head -n1)}"
out="$(realpath -m "${2:-$root/build/molten_blender.zip}")"
plugin="${3:-$root/build/libmolten_vdb.so}"
if [ -z "$module" ] || [ ! -f "$module" ]; then
  echo "package_blender_addon: no built module (build the molten_python target first)" >&2
  exit 1
fi
stage="$(mktemp -d)"
trap 'rm -rf "$stage"' EXIT
mkdir -p "$stage/molten_blender"
cp "$root"/blender/molten_blender/*.py "$stage/molten_blender/"
cp "$module" "$stage/molten_blender/"
if [ -f "$plugin" ]; then cp "$plugin" "$stage/molten_blender/"; fi
mkdir -p "$(dirname "$out")"
rm -f "$out"
# Python's zipfile (stdlib) rather than the zip tool, which Debian does not install by default.
(cd "$stage" && /usr/bin/python3 -m zipfile -c "$out" molten_blender)
echo "package_blender_addon: $out"
