"""``mtlstudio render``: one material, one image (see docs/rendering.md)."""

from __future__ import annotations

import math
import os
import sys

from mtlstudio.mtl.check import check_file
from mtlstudio.mtl.document import display_text


def add_parser(sub):
    r = sub.add_parser("render", help="render one material to an image (PNG, EXR, JPEG, TIFF)",
                       description="Render a material of an MTL file with the Blinn-Phong preview.")
    r.add_argument("file", metavar="FILE.mtl")
    r.add_argument("--material", "-m", metavar="NAME", help="the material (default: the first one)")
    r.add_argument("-o", "--output", required=True, metavar="OUT", help="output image: .png .exr .jpg .tif")
    r.add_argument("--size", type=int, default=512, help="image width and height in pixels (default 512)")
    r.add_argument("--mesh", default="sphere", help="sphere, cube, plane or PATH.obj (default sphere)")
    r.add_argument("--scale", default="1,1,1", metavar="SX,SY,SZ", help="model scale (default 1,1,1)")
    r.add_argument("--camera", default="0,0,3", metavar="X,Y,Z", help="camera position; it looks at the origin")
    r.add_argument("--fov", type=float, default=45.0, metavar="DEG", help="vertical field of view (default 45)")
    r.add_argument("--light", action="append", default=[], metavar="SPEC",
                   help="directional:X,Y,Z[:R,G,B] | point:X,Y,Z[:R,G,B[:KC,KL,KQ]] | "
                        "spot:X,Y,Z:DX,DY,DZ[:R,G,B[:INNER,OUTER[:KC,KL,KQ]]], each optionally :id=F:is=F; "
                        "repeatable (default: the studio rig)")
    r.add_argument("--ambient", default=None, metavar="R,G,B", help="ambient light Ia (default 0.1,0.1,0.1)")
    r.add_argument("--shading", choices=("phong", "gouraud", "flat"), default="phong")
    r.add_argument("--model", choices=("blinn-phong", "phong"), default="blinn-phong")
    r.add_argument("--energy-normalized", action="store_true", help="multiply specular by (Ns+8)/(8 pi)")
    r.add_argument("--msaa", type=int, choices=(1, 2, 4, 8), default=1, help="samples per pixel (default 1)")
    r.add_argument("--filter", choices=("nearest", "bilinear", "trilinear"), default="trilinear",
                   help="texture filtering (default trilinear, mipmapped)")
    r.add_argument("--reference", action="store_true", help="render with the float64 numpy reference")
    r.add_argument("--allow-outside", action="store_true", help="read textures outside the MTL's folder")
    from mtlstudio.cli.convert import add_convention

    add_convention(r)
    return r


def run(args) -> int:
    from mtlstudio.api import MtlstudioError, find_material
    from mtlstudio.preview import Camera, Scene, Settings, render_material
    from mtlstudio.images import image_format, write_image
    from mtlstudio.geometry.model import get_mesh
    from mtlstudio.preview.scene import DEFAULT_AMBIENT, DEFAULT_LIGHTS, SpecError, parse_light, parse_vec3

    where = display_text(args.file)

    def fail(msg):
        print(f"mtlstudio render: error: {msg}", file=sys.stderr)
        return 1

    try:
        image_format(args.output)
        lights = tuple(parse_light(s) for s in args.light) or DEFAULT_LIGHTS
        ambient = parse_vec3(args.ambient, "--ambient") if args.ambient else DEFAULT_AMBIENT
        camera = parse_vec3(args.camera, "--camera")
        scale = parse_vec3(args.scale, "--scale")
    except (SpecError, ValueError) as e:
        return fail(str(e))
    if not (0 < args.fov < 180) or not math.isfinite(args.fov):
        return fail(f"--fov must be between 0 and 180 degrees, got {args.fov:g}")
    if not 1 <= args.size <= 16384:
        return fail(f"--size must be 1..16384, got {args.size}")
    try:
        doc, diags = check_file(args.file, allow_outside=args.allow_outside)
    except OSError as e:
        return fail(f"{where}: cannot read the file: {e.strerror or e}")
    errors = [d for d in diags if d.is_error]
    for d in errors:  # (the statements they are about are skipped; the rest of the material is used)
        print(d.format(where), file=sys.stderr)
    if doc.binary_at is not None:
        return 1
    try:
        mat = find_material(doc, args.material, where)
    except MtlstudioError as e:
        return fail(str(e))
    try:
        mesh = get_mesh(args.mesh)
    except (OSError, ValueError) as e:
        return fail(f"--mesh {args.mesh}: {e}")
    except Exception as e:  # trimesh raises many kinds on a broken OBJ
        return fail(f"--mesh {args.mesh}: cannot read the mesh ({type(e).__name__}: {e})")
    settings = Settings(size=args.size, shading=args.shading, model=args.model, msaa=args.msaa,
                        energy_normalized=args.energy_normalized, scale=scale, filtering=args.filter)
    scene = Scene(lights, ambient, Camera(camera, (0.0, 0.0, 0.0), args.fov))
    try:
        image, warnings = render_material(mat, os.path.dirname(os.path.abspath(args.file)), mesh, scene, settings,
                                          reference=args.reference, allow_outside=args.allow_outside,
                                          convention=args.convention)
    except ValueError as e:
        return fail(str(e))
    except RuntimeError as e:  # no GL context
        return fail(f"{e}; --reference renders without OpenGL")
    for w in warnings:
        print(f"{where}: warning: material '{mat.display_name}': {w}", file=sys.stderr)
    try:
        write_image(args.output, image)
    except OSError as e:
        return fail(str(e))
    return 1 if errors else 0



