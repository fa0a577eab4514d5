"""``mtlstudio render``: one material, one image (see docs/rendering.md); the work is
``batch.render``'s, the same as ``mtlstudio.render``'s."""

from __future__ import annotations

import sys

from mtlstudio.mtl.document import display_text


def add_parser(sub):
    from mtlstudio.options import RenderOptions, add_arguments

    r = sub.add_parser("render", help="render one material to an image (PNG, EXR, JPEG, TIFF)",
                       description="Render a material of an MTL file with the Blinn-Phong preview.")
    r.add_argument("path", metavar="FILE.mtl")
    add_arguments(r, RenderOptions)
    return r


def run(args) -> int:
    import tempfile

    from mtlstudio.batch.render import draw, read_source
    from mtlstudio.errors import MtlstudioError
    from mtlstudio.images import write_image
    from mtlstudio.options import OptionError, RenderOptions

    def fail(msg):
        print(f"mtlstudio render: error: {msg}", file=sys.stderr)
        return 1

    try:
        opts = RenderOptions.from_args(args)
    except OptionError as e:
        return fail(e.flag_message)
    where = display_text(args.path)
    with tempfile.TemporaryDirectory(prefix="mtlstudio-render-") as scratch:  # (a usdz's textures, taken out)
        try:
            source = read_source(args.path, opts, scratch)
        except (MtlstudioError, OSError) as e:
            return fail(str(e))
        # an MTL's errors (printed: the rest of the material is used) make the exit 1
        for d in source.errors:
            print(d.format(where), file=sys.stderr)
        if source.material is None:
            return 1
        try:
            image, warnings = draw(source, opts)
        except OptionError as e:
            return fail(e.flag_message)
        except MtlstudioError as e:
            return fail(str(e))
    for w in warnings:
        print(f"{where}: warning: material '{display_text(source.name)}': {w}", file=sys.stderr)
    try:
        write_image(opts.output, image)
    except OSError as e:
        return fail(str(e))
    return 1 if source.errors else 0
