#!/usr/bin/env bash
# tools/render_gallery.sh [BUILD_DIR]: renders the README's gallery, the textured glTF files of Debian's
# assimp-testmodels (/usr/share/assimp/models/glTF2), with the path tracer to docs/images/gallery-*.png.
#
# BUILD_DIR holds the raystack binary (default build/release, as `tools/run build` leaves it). Each file
# keeps its own framing (the default camera, scene_defaults.h) and light: the scenes without lights get
# the headlight, except ClearCoatTest, whose emissive labels would be its only light (so no headlight is
# added): it is lit by scenes/sky.hdr, which its coats reflect. About 16 minutes on 2 busy lavapipe cores.
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${1:-$root/build/release}
raystack=$build/raystack
models=/usr/share/assimp/models/glTF2
out=$root/docs/images

[[ -x $raystack ]] || { echo "render_gallery.sh: no raystack binary in $build (run tools/run build)" >&2; exit 1; }
[[ -d $models ]] || { echo "render_gallery.sh: $models is absent (apt install assimp-testmodels)" >&2; exit 1; }
export XDG_RUNTIME_DIR=${XDG_RUNTIME_DIR:-/tmp}

# name, file under $models, samples per pixel, extra options
render() {
    local name=$1 file=$2 spp=$3
    shift 3
    echo "render_gallery.sh: $file -> docs/images/gallery-$name.png" >&2
    "$raystack" render "$models/$file" -o "$out/gallery-$name.png" --integrator path --width 256 --height 256 \
        --spp "$spp" --seed 1 "$@"
}

render box-textured BoxTextured-glTF-Binary/BoxTextured.glb 64
render texture-transform textureTransform/TextureTransformTest.gltf 64
render texcoords BoxTexcoords-glTF/boxTexcoords.gltf 64
render clearcoat ClearCoat-glTF/ClearCoatTest.gltf 32 --environment "$root/scenes/sky.hdr"
