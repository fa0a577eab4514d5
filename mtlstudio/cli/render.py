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
    r.add_argument("--model", choices=("blinn-phong", "phong", "usdpreviewsurface"), default=None,
                   help="the shading model: blinn-phong (default for an MTL), phong, or usdpreviewsurface (what "
                        "the exported USD looks like; the default, and the only one, for a USD file)")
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
    from mtlstudio.images import image_format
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
    usd = args.file.lower().endswith((".usd", ".usda", ".usdc", ".usdz"))
    model = args.model or ("usdpreviewsurface" if usd else "blinn-phong")
    if usd and model != "usdpreviewsurface":
        return fail(f"{where}: a USD material renders with --model usdpreviewsurface, not {model}")
    import tempfile

    with tempfile.TemporaryDirectory(prefix="mtlstudio-render-") as scratch:  # (a usdz's textures, taken out)
        return _render(args, where, usd, model, scratch, fail, lights, ambient, camera, scale)


def _render(args, where, usd, model, scratch, fail, lights, ambient, camera, scale) -> int:
    from mtlstudio.api import MtlstudioError
    from mtlstudio.geometry.model import get_mesh
    from mtlstudio.images import write_image
    from mtlstudio.preview import Camera, Scene, Settings, render_material

    try:
        source, said = _usd_material(args, where, scratch) if usd else _mtl_material(args, where)
    except (MtlstudioError, OSError) as e:
        return fail(str(e))
    # an MTL's errors (printed: the rest of the material is used) make the exit 1; a USD file's
    # notes (textures not read) are warnings
    errors, notes = ([], said) if usd else (said, [])
    if source is None:
        return 1
    try:
        mesh = get_mesh(args.mesh)
    except (OSError, ValueError) as e:
        return fail(f"--mesh {args.mesh}: {e}")
    except Exception as e:  # trimesh raises many kinds on a broken OBJ
        return fail(f"--mesh {args.mesh}: cannot read the mesh ({type(e).__name__}: {e})")
    settings = Settings(size=args.size, shading=args.shading, model=model, msaa=args.msaa,
                        energy_normalized=args.energy_normalized, scale=scale, filtering=args.filter)
    scene = Scene(lights, ambient, Camera(camera, (0.0, 0.0, 0.0), args.fov))
    folder = os.path.dirname(os.path.abspath(args.file))
    try:
        if usd:
            from mtlstudio.preview.pipeline import render_surface

            image, warnings = render_surface(source, folder, mesh, scene, settings, reference=args.reference)
            warnings = notes + warnings
        else:
            from mtlstudio.usd.look import render_surface_of

            draw = render_surface_of if model == "usdpreviewsurface" else render_material
            image, warnings = draw(source, folder, mesh, scene, settings, reference=args.reference,
                                   allow_outside=args.allow_outside, convention=args.convention)
    except ValueError as e:
        return fail(str(e))
    except RuntimeError as e:  # no GL context
        return fail(f"{e}; --reference renders without OpenGL")
    name = source.name if usd else source.display_name
    for w in warnings:
        print(f"{where}: warning: material '{display_text(name)}': {w}", file=sys.stderr)
    try:
        write_image(args.output, image)
    except OSError as e:
        return fail(str(e))
    return 1 if errors else 0


def _mtl_material(args, where):
    """``(Material, errors)`` of an MTL file (the errors printed: their statements are skipped and
    the rest of the material is used), or ``(None, errors)`` for a binary file."""
    from mtlstudio.api import find_material

    try:
        doc, diags = check_file(args.file, allow_outside=args.allow_outside)
    except OSError as e:
        raise OSError(f"{where}: cannot read the file: {e.strerror or e}") from None
    errors = [d for d in diags if d.is_error]
    for d in errors:
        print(d.format(where), file=sys.stderr)
    if doc.binary_at is not None:
        return None, errors
    return find_material(doc, args.material, where), errors


def _usd_material(args, where, scratch: str):
    """``(SurfaceInputs, warnings)`` of a USD file's UsdPreviewSurface material (``-m`` NAME, else
    the first); layers and textures from outside the file's folder are not read unless allowed."""
    from mtlstudio.api import MtlstudioError
    from mtlstudio.mtl.resolver import read_input
    from mtlstudio.preview.surface import SurfaceInputs
    from mtlstudio.usd.look import usd_surfaces
    from mtlstudio.usd.importer import CompositionError, check_composition

    read_input(args.file)  # (a regular file within the size limit, or a clear OSError)
    try:
        check_composition(args.file, allow_outside=args.allow_outside)
        found = usd_surfaces(args.file)
    except CompositionError as e:
        raise MtlstudioError(str(e)) from None
    except Exception as e:  # USD raises Tf errors of many kinds
        from mtlstudio.usd.package import usd_message

        raise MtlstudioError(f"{where}: cannot read the USD file ({usd_message(e)})") from None
    if not found:
        raise MtlstudioError(f"{where}: no UsdPreviewSurface material in the file")
    names = [n for n, _ in found]
    if args.material is not None and args.material not in names:
        raise MtlstudioError(f"{where}: no material '{args.material}' (it has: {', '.join(names[:20])})")
    surf = dict(found)[args.material] if args.material is not None else found[0][1]
    root = os.path.realpath(os.path.dirname(os.path.abspath(args.file)))
    kept, notes = {}, []
    for key, t in surf.textures.items():
        if ".usdz[" in t.path:  # inside the package: taken out into the scratch folder
            from dataclasses import replace

            from mtlstudio.usd.importer import unpacked

            kept[key] = replace(t, path=unpacked(t.path, scratch))
        elif os.path.realpath(t.path).startswith(root + os.sep) or args.allow_outside:
            kept[key] = t
        else:
            notes.append(f"{key} texture '{display_text(t.path)}' leaves the file's folder; it is not read "
                         "(use --allow-outside to read it)")
    return SurfaceInputs(surf.name, surf.values, kept), notes
