#!/usr/bin/env bash
# Regenerates the path-traced references in tests/references/ with Mitsuba 3 (pinned),
# installing it in tools/reference/.venv first if it is missing: all of them (about an
# hour and a half on two cores: llvm_ad_rgb variant, 2048 samples per pixel, 640x360),
# or the ones named (`make_references.sh sky_sun_d2 sky_colour_d3`). After a change to
# render_reference.py, tools/reference/check_references.py tells which references still
# hold (and records that in their sidecars) and which to render again here.
set -euo pipefail
cd "$(dirname "$0")/../.."
venv=tools/reference/.venv
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c "import mitsuba" 2>/dev/null; then
    python3 -m venv "$venv"
    "$venv/bin/pip" install -q -r tools/reference/requirements.txt
fi
only=("$@")
render() {
    if [ ${#only[@]} -gt 0 ]; then
        local name wanted=0
        name=$(basename "$2" .exr)
        for n in "${only[@]}"; do [ "$n" = "$name" ] && wanted=1; done
        [ $wanted = 1 ] || return 0
    fi
    # Dr.Jit lists the arrays still alive at exit on stderr; only the summary matters.
    "$venv/bin/python" tools/reference/render_reference.py "$@" --spp "${SPP:-2048}" 2> >(grep -a -v -e "^ - " -e "jit_" >&2)
}
out=tests/references
render tests/scenes/calibration.toml "$out/calibration_d2.exr" --depth 2
render tests/scenes/bunny_sky.toml "$out/bunny_sky_d2.exr" --depth 2
render tests/scenes/cornell.toml "$out/cornell_d2.exr" --depth 2
render tests/scenes/cornell.toml "$out/cornell_d3.exr" --depth 3
render assets/default.toml "$out/default_d2.exr" --depth 2
render assets/default.toml "$out/default_d3.exr" --depth 3
render assets/default.toml "$out/default_sky_d2.exr" --depth 2 --lights none
render tests/scenes/arcade.toml "$out/arcade_d2.exr" --depth 2
render tests/scenes/arcade.toml "$out/arcade_d3.exr" --depth 3
render tests/scenes/orientation.toml "$out/orientation_d2.exr" --depth 2
render tests/scenes/inward.toml "$out/inward_d2.exr" --depth 2
for scene in sky_sun sky_window sky_colour interior_room interior_courtyard; do
    render "tests/scenes/$scene.toml" "$out/${scene}_d2.exr" --depth 2
    render "tests/scenes/$scene.toml" "$out/${scene}_d3.exr" --depth 3
done
