"""One options model: what ``render``, ``thumbs`` and ``convert`` can be asked, as frozen dataclasses.

Each field carries its flag, choices, bounds, default and help (an ``Opt`` in its metadata), and
everything else is read from there: the command line's parsers (``add_arguments``), the API's
keyword arguments and their signatures (``build``, ``signature``), the batch jobs (they take these
objects), and the flag tables of ``docs/cli.md`` (``docgen``).  Values are checked once, when an
options object is made, whoever makes it::

    >>> RenderOptions(size=0)
    Traceback (most recent call last):
    OptionError: size must be 1..16384, got 0

The command line says the same with the flag (``--size must be 1..16384, got 0``).  Nothing here
imports numpy, GL or USD.
"""

from __future__ import annotations

import dataclasses
import inspect
import math
import operator
from dataclasses import dataclass
from typing import ClassVar

from mtlstudio.errors import MtlstudioError

SCHEDULER_ENV = "MTLSTUDIO_SCHEDULER"
DISTRIBUTED_HINT = 'pip install "mtlstudio[distributed]"'
IMAGE_FORMATS = ("png", "jpg", "exr", "tif")
USD_FORMATS = ("usda", "usdc", "usdz")
TEXTURE_MODES = ("reference", "copy")
CONVENTIONS = ("auto", "spec", "blender")
ROUGHNESS_MODES = ("beckmann", "blender", "adobe")
UP_CHOICES = ("auto", "y", "z")  # (geometry.model.up_of: how auto decides)
LIGHT_SYNTAX = ("directional:X,Y,Z[:R,G,B] | point:X,Y,Z[:R,G,B[:KC,KL,KQ]] | "
                "spot:X,Y,Z:DX,DY,DZ[:R,G,B[:INNER,OUTER[:KC,KL,KQ]]], each optionally :id=F:is=F")


class OptionError(MtlstudioError, ValueError):
    """A value an option cannot take.  ``str()`` names the API's keyword (``size must be ...``);
    ``flag_message`` names the command line's flag (``--size must be ...``)."""

    def __init__(self, name: str, flag: str, problem: str, text: str | None = None):
        super().__init__(text or (f"{name}{problem}" if problem.startswith(":") else f"{name} {problem}"))
        self.name, self.flag, self.problem, self.text = name, flag, problem, text

    @property
    def flag_message(self) -> str:
        if self.text:
            return self.text
        return f"{self.flag}{self.problem}" if self.problem.startswith(":") else f"{self.flag} {self.problem}"


class Opt:
    """What a field is to the command line, the API and the docs.  (A plain class, not a
    dataclass: dozens of them are made at import, and a dataclass's generated methods cost a CLI
    start-up milliseconds.)"""

    __slots__ = ("flag", "help", "kind", "short", "metavar", "choices", "bounds", "open_bounds", "unit", "required",
                 "doc", "doc_default", "doc_flag")

    def __init__(self, flag: str, help: str, kind: str = "str", short: str | None = None, metavar: str | None = None,
                 choices: tuple | None = None, bounds: tuple | None = None, open_bounds: bool = False, unit: str = "",
                 required: bool = False, doc: str | None = None, doc_default: str | None = None,
                 doc_flag: str | None = None):
        self.flag = flag  # "--size"
        self.help = help  # the line of --help
        self.kind = kind  # str | int | float | bool | vec3 | lights
        self.short = short  # "-m"
        self.metavar = metavar
        self.choices = choices
        self.bounds = bounds  # (low, high), inclusive; None: open on that side
        self.open_bounds = open_bounds  # (low, high) exclusive
        self.unit = unit  # " degrees": said after the bounds
        self.required = required  # on the command line (the API takes it as an argument)
        self.doc = doc  # docs/cli.md's meaning (default: the help)
        self.doc_default = doc_default  # docs/cli.md's default (default: the value)
        self.doc_flag = doc_flag  # docs/cli.md's first column (default: from flag, choices, metavar)

    def __repr__(self) -> str:
        return f"Opt({self.flag!r})"


def option(default, flag: str, help: str, **opt):
    """A dataclass field that is an option."""
    return dataclasses.field(default=default, metadata={"opt": Opt(flag, help, **opt)})


def _whole(value, name: str, flag: str) -> int:
    if isinstance(value, bool):
        raise OptionError(name, flag, f"must be a whole number, got {value!r}")
    if isinstance(value, float) and value.is_integer():
        return int(value)
    try:
        return operator.index(value)
    except TypeError:
        raise OptionError(name, flag, f"must be a whole number, got {value!r}") from None


def _number(value, name: str, flag: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) and not hasattr(value, "__float__"):
        raise OptionError(name, flag, f"must be a number, got {value!r}")
    v = float(value)
    if not math.isfinite(v):
        raise OptionError(name, flag, f"must be finite, got {v:g}")
    return v


def _vec3(value, name: str, flag: str) -> tuple[float, float, float]:
    from mtlstudio.preview.scene import SpecError, parse_vec3

    if isinstance(value, str):
        try:
            return parse_vec3(value, flag if flag == name else name)
        except SpecError as e:
            raise OptionError(name, flag, ": " + str(e).split(": ", 1)[1]) from None
    try:
        items = tuple(value)
    except TypeError:
        raise OptionError(name, flag, f": expected 3 numbers, got {value!r}") from None
    if len(items) != 3:
        raise OptionError(name, flag, f": expected 3 numbers, got {len(items)}")
    vals = tuple(_number(v, name, flag) for v in items)
    return vals  # type: ignore[return-value]


def _lights(value, name: str, flag: str) -> tuple:
    from mtlstudio.preview.scene import Light, SpecError, parse_light

    if isinstance(value, (str, Light)):
        value = [value]
    out = []
    for item in value or ():
        if isinstance(item, Light):
            out.append(item)
        elif isinstance(item, str):
            try:
                out.append(parse_light(item))
            except SpecError as e:
                raise OptionError(name, flag, "", str(e)) from None
        else:
            raise OptionError(name, flag, f": each light is a spec ({LIGHT_SYNTAX.split(' | ')[0]}...) or a "
                                          f"Light, got {item!r}")
    return tuple(out)


def _text(value, name: str, flag: str) -> str:
    if hasattr(value, "__fspath__"):
        import os

        value = os.fspath(value)
    if not isinstance(value, str):
        raise OptionError(name, flag, f"must be text, got {value!r}")
    return value


def _bounds(v, name: str, o: Opt):
    lo, hi = o.bounds
    bad = (lo is not None and (v <= lo if o.open_bounds else v < lo)) or \
          (hi is not None and (v >= hi if o.open_bounds else v > hi))
    if not bad:
        return
    shown = f"{v:g}" if isinstance(v, float) else str(v)
    if o.open_bounds:
        raise OptionError(name, o.flag, f"must be between {lo:g} and {hi:g}{o.unit}, got {shown}")
    if hi is None:
        raise OptionError(name, o.flag, f"must be {lo} or more, got {shown}")
    raise OptionError(name, o.flag, f"must be {lo}..{hi}, got {shown}")


def coerce(name: str, o: Opt, value, none_ok: bool = False):
    """The value of one option, checked; ``OptionError`` says what is wrong.  ``none_ok``: None
    stands for "not given" (the field's default is None: chosen later, from the input)."""
    if value is None and none_ok:
        return None
    if o.kind == "bool":
        if not isinstance(value, bool):
            raise OptionError(name, o.flag, f"must be True or False, got {value!r}")
        return value
    if o.kind == "vec3":
        return _vec3(value, name, o.flag)
    if o.kind == "lights":
        return _lights(value, name, o.flag)
    if o.kind == "int":
        value = _whole(value, name, o.flag)
    elif o.kind == "float":
        value = _number(value, name, o.flag)
    else:
        value = _text(value, name, o.flag)
    if o.choices is not None and value not in o.choices:
        raise OptionError(name, o.flag, f"must be one of {', '.join(map(str, o.choices))}, got {value!r}")
    if o.bounds is not None:
        _bounds(value, name, o)
    return value


class Options:
    """The shared behaviour of every options class (each a frozen dataclass)."""

    COMMAND: ClassVar[str] = ""
    OUTDIR_DOC: ClassVar[str] = ""  # a batch's -o OUTDIR, in docs/cli.md

    def __post_init__(self):
        for f in dataclasses.fields(self):
            o = f.metadata.get("opt")
            if o is not None:
                value = coerce(f.name, o, getattr(self, f.name), none_ok=f.default is None)
                object.__setattr__(self, f.name, value)
        self.check()

    def check(self) -> None:
        """Rules between fields (a class may add them)."""

    @classmethod
    def opts(cls) -> list[tuple[dataclasses.Field, Opt]]:
        return [(f, f.metadata["opt"]) for f in dataclasses.fields(cls) if "opt" in f.metadata]

    @classmethod
    def build(cls, options=None, **kwargs):
        """An options object from ``options`` (one of this class, or None) with ``kwargs`` over it; a
        keyword that is not an option is a ``TypeError``, as for any Python function."""
        names = {f.name for f in dataclasses.fields(cls)}
        unknown = sorted(set(kwargs) - names)
        if unknown:
            raise TypeError(f"unexpected keyword argument(s): {', '.join(unknown)} "
                            f"(the options are: {', '.join(sorted(names))})")
        if options is None:
            return cls(**kwargs)
        if not isinstance(options, cls):
            raise TypeError(f"options must be a {cls.__name__}, got {type(options).__name__}")
        return dataclasses.replace(options, **kwargs) if kwargs else options

    @classmethod
    def from_args(cls, args):
        """From a parsed command line (``add_arguments``): an option not given keeps its default."""
        given = {f.name: getattr(args, f.name) for f, _ in cls.opts() if getattr(args, f.name, None) is not None}
        return cls(**given)


def add_arguments(parser, cls) -> None:
    """Declare ``cls``'s options on an argparse parser: each flag with its help, choices and kind;
    values arrive unchecked (``None`` when not given) and ``cls.from_args`` checks them."""
    for f, o in cls.opts():
        names = [o.flag] + ([o.short] if o.short else [])
        kw: dict = {"dest": f.name, "help": o.help}
        if o.kind == "bool":
            kw.update(action="store_true", default=None)
        elif o.kind == "lights":
            kw.update(action="append", default=None, metavar=o.metavar or "SPEC")
        else:
            kw.update(default=None, metavar=o.metavar)
            if o.kind == "int":
                kw["type"] = int
            elif o.kind == "float":
                kw["type"] = float
            if o.choices is not None:
                kw["choices"] = tuple(c for c in o.choices if c is not None)
                kw.pop("metavar")
                if o.metavar:
                    kw["metavar"] = o.metavar
        if o.required:
            kw["required"] = True
        parser.add_argument(*names, **kw)


def signature(cls, leading: tuple[str, ...] = (), extra: dict | None = None, only: tuple[str, ...] | None = None):
    """The signature an API function shows (``help(mtlstudio.render)``): ``leading`` names taken by
    position (the first ones without a default), then the options as keywords with their defaults,
    then ``extra`` (name -> default: what only the API has), then ``options``."""
    P = inspect.Parameter
    params = [P(name, P.POSITIONAL_OR_KEYWORD) for name in leading if name not in {f.name for f, _ in cls.opts()}]
    fields = {f.name: f for f, _ in cls.opts()}
    for name in leading:
        if name in fields:
            params.append(P(name, P.POSITIONAL_OR_KEYWORD, default=fields[name].default))
    for f, _ in cls.opts():
        if f.name not in leading and (only is None or f.name in only):
            params.append(P(f.name, P.KEYWORD_ONLY, default=f.default))
    for name, default in (extra or {}).items():
        params.append(P(name, P.KEYWORD_ONLY, default=default))
    params.append(P("options", P.KEYWORD_ONLY, default=None))
    return inspect.Signature(params)


def doc_rows(cls) -> list[tuple[str, str, str]]:
    """``(option, default, meaning)`` for docs/cli.md's table of a command."""
    rows = []
    for f, o in cls.opts():
        if o.doc_flag is not None:
            flag = o.doc_flag
        else:
            arg = o.metavar or ("|".join(str(c) for c in o.choices if c is not None) if o.choices else
                                None if o.kind == "bool" else f.name.upper())
            flag = f"`{o.flag}{' ' + arg if arg else ''}`" + (f", `{o.short}`" if o.short else "")
        if o.doc_default is not None:
            default = o.doc_default
        elif o.kind == "bool":
            default = "off"
        elif o.required:
            default = "(required)"
        else:
            default = str(f.default)
        rows.append((flag, default, o.doc or o.help))
    return rows


def table(cls) -> str:
    """The markdown table of a command's options (docs/cli.md), ``-o OUTDIR`` first for a batch."""
    rows = ([("`-o OUTDIR`", "(required)", cls.OUTDIR_DOC)] if cls.OUTDIR_DOC else []) + doc_rows(cls)
    out = ["| Option | Default | Meaning |", "|---|---|---|"]
    out += ["| " + " | ".join(cell.replace("|", "\\|") for cell in row) + " |" for row in rows]
    return "\n".join(out)


# -- the commands' options ------------------------------------------------------------------------
_MESH_HELP = "sphere, cube, plane or PATH.obj"
_ALLOW_TEXTURES = "read textures outside the MTL's folder"


def _size(default: int, high: int, help: str, doc: str):
    return option(default, "--size", help, kind="int", bounds=(1 if high > 8192 else 8, high), metavar="N", doc=doc)


def _jobs(help: str, doc: str):
    return option(None, "--jobs", help, kind="int", bounds=(1, None), metavar="N", doc=doc,
                  doc_default="chosen from the batch")


def _lights_field(help: str, doc_flag: str | None = None, doc: str | None = None):
    return option((), "--light", help, kind="lights", metavar="SPEC", doc_flag=doc_flag, doc=doc, doc_default="the studio rig")


def _ambient(help: str):
    return option((0.1, 0.1, 0.1), "--ambient", help, kind="vec3", metavar="R,G,B", doc_default="0.1,0.1,0.1",
                  doc="ambient light Ia")


def _msaa(help: str, doc: str):
    return option(1, "--msaa", help, kind="int", choices=(1, 2, 4, 8), doc=doc)


def _scheduler():
    return option(None, "--scheduler", "run the batch on a Dask cluster: a scheduler's address (tcp://host:8786) or "
                  f"local:N for a local cluster of N worker processes (default: ${SCHEDULER_ENV}, else local "
                  f"processes; needs {DISTRIBUTED_HINT}); inputs and outputs must be on a file system every worker "
                  "shares", metavar="ADDRESS", doc_default=f"`${SCHEDULER_ENV}`, else local processes",
                  doc="run the batch on a Dask cluster, one task per input (`tcp://host:8786`, or `local:N`); see "
                      "[distributed.md](distributed.md)")


def _convention(doc: str):
    return option("auto", "--convention", "how the maps are meant: spec (map_Ns multiplies Ns, refl is a reflection "
                  "map), blender (Blender's OBJ exporter: map_Ns is roughness, refl is metallic, read from the "
                  "-imfchan channel) or auto (default: blender when the file's header says Blender wrote it)",
                  choices=CONVENTIONS, doc=doc)


@dataclass(frozen=True)
class RenderOptions(Options):
    """``mtlstudio render`` / ``mtlstudio.render``: one material, one image."""

    COMMAND: ClassVar[str] = "render"
    material: str | None = option(None, "--material", "the material (default: the first one)", short="-m",
                                  metavar="NAME", doc_default="the first material", doc="which material")
    output: str | None = option(None, "-o", "output image: .png .exr .jpg .tif", short="--output", metavar="OUT",
                                required=True, doc_flag="`-o OUT`", doc="the image to write (atomically)")
    size: int = _size(512, 16384, "image width and height in pixels (default 512)", "width and height in pixels")
    mesh: str = option("sphere", "--mesh", f"{_MESH_HELP} (default sphere)", metavar=None,
                       doc_flag="`--mesh sphere|cube|plane|PATH.obj`",
                       doc="what to draw the material on (an OBJ is centred and fitted into the unit sphere)")
    scale: tuple = option((1.0, 1.0, 1.0), "--scale", "model scale (default 1,1,1)", kind="vec3", metavar="SX,SY,SZ",
                          doc_default="1,1,1", doc="model scale (non-uniform and singular scales are fine)")
    camera: tuple = option((0.0, 0.0, 3.0), "--camera", "camera position; it looks at the origin", kind="vec3",
                           metavar="X,Y,Z", doc_default="0,0,3", doc="camera position; it looks at the origin, +Y up")
    fov: float = option(45.0, "--fov", "vertical field of view (default 45)", kind="float", bounds=(0.0, 180.0),
                        open_bounds=True, unit=" degrees", metavar="DEG", doc_default="45",
                        doc="vertical field of view")
    lights: tuple = _lights_field(f"{LIGHT_SYNTAX}; repeatable (default: the studio rig)",
                                  doc_flag="`--light SPEC`",
                                  doc="`directional:X,Y,Z[:R,G,B]`, `point:X,Y,Z[:R,G,B[:KC,KL,KQ]]`, "
                                      "`spot:X,Y,Z:DX,DY,DZ[:R,G,B[:INNER,OUTER[:KC,KL,KQ]]]`, each optionally "
                                      "`:id=F:is=F`; repeatable")
    ambient: tuple = _ambient("ambient light Ia (default 0.1,0.1,0.1)")
    shading: str = option("phong", "--shading", "per-pixel, per-vertex or per-facet lighting (default phong)",
                          choices=("phong", "gouraud", "flat"), doc="per-pixel, per-vertex or per-facet lighting")
    model: str | None = option(None, "--model", "the shading model: blinn-phong (default for an MTL), phong, or "
                               "usdpreviewsurface (what the exported USD looks like; the default, and the only one, "
                               "for a USD file)", choices=("blinn-phong", "phong", "usdpreviewsurface"),
                               doc_default="blinn-phong (usdpreviewsurface for a USD file)",
                               doc="the shading model: Blinn-Phong or Phong specular, or the UsdPreviewSurface "
                                   "preview, what the exported USD looks like "
                                   "([rendering.md](rendering.md#usdpreviewsurface-what-the-exported-usd-will-look-like))")
    energy_normalized: bool = option(False, "--energy-normalized", "multiply specular by (Ns+8)/(8 pi)", kind="bool",
                                     doc="multiply the specular term by (Ns + 8) / (8π)")
    msaa: int = _msaa("samples per pixel (default 1)", "samples per pixel (clamped to what the GPU offers, with a "
                      "warning)")
    up: str = option("auto", "--up", "which axis of an OBJ points up: y, z, or auto (default: the file's own hints: "
                     "a comment saying Z-up, a Gazebo/SDF model folder; else y)", choices=UP_CHOICES,
                     doc="which axis of an OBJ points up (a Z-up model is turned upright): `auto` reads the file's "
                         "own hints, a comment in its first lines saying Z-up / Y-up or a Gazebo / SDF model folder "
                         "(`model.sdf`, `model.config`), else y; see [mtl-semantics.md](mtl-semantics.md)")
    filter: str = option("trilinear", "--filter", "texture filtering (default trilinear, mipmapped)",
                         choices=("nearest", "bilinear", "trilinear"), doc="texture filtering")
    reference: bool = option(False, "--reference", "render with the float64 numpy reference", kind="bool",
                             doc="render with the float64 numpy reference instead of OpenGL")
    allow_outside: bool = option(False, "--allow-outside", _ALLOW_TEXTURES, kind="bool")
    convention: str = _convention("how the maps are meant: under `blender`, `map_Ns` is a roughness texture, "
                                  "previewed as Blender's exponent of it, 1000 (1 − r)²; see "
                                  "[Conventions](mtl-semantics.md#conventions-spec-and-blender)")

    def check(self) -> None:
        if self.output is not None:
            import os

            ext = os.path.splitext(self.output)[1].lower()
            if ext not in (".png", ".exr", ".jpg", ".jpeg", ".tif", ".tiff"):
                raise OptionError("output", "-o", "", f"{self.output}: unknown image format '{ext}' (use .png, "
                                                      ".exr, .jpg or .tif)")


@dataclass(frozen=True)
class ThumbnailOptions(Options):
    """``mtlstudio thumbs`` / ``mtlstudio.thumbnails``: batch thumbnails and contact sheets."""

    COMMAND: ClassVar[str] = "thumbs"
    OUTDIR_DOC: ClassVar[str] = "where the images go"
    size: int = _size(256, 8192, "thumbnail size in pixels (default 256)", "thumbnail size")
    mesh: str = option("sphere", "--mesh", f"{_MESH_HELP} for materials (default sphere)",
                       doc_flag="`--mesh sphere|cube|plane|PATH.obj`", doc="what materials are shown on")
    jobs: int | None = _jobs("processes rendering at once: this one and N-1 workers (default: chosen from the batch: "
                             "one for a small batch, up to the cores for a large one)",
                             "processes rendering at once: this one and N - 1 workers sharing one job queue; by "
                             "default one for a small batch, up to the number of cores when the work pays for the "
                             "workers' start (about 0.5 s each), never more than the images")
    sheet: bool = option(False, "--sheet", "also write OUTDIR/<stem>.<ext>, a labelled contact sheet", kind="bool",
                         doc="also a labelled contact sheet per `.mtl`")
    format: str = option("png", "--format", "image format (default png)", choices=IMAGE_FORMATS, doc="image format")
    lights: tuple = _lights_field("as in `render` (default: studio rig)", doc="as in `render`")
    ambient: tuple = _ambient("as in `render` (default 0.1,0.1,0.1)")
    msaa: int = _msaa("samples per pixel (default 1; 4 gives smoother edges at about 2.5x the time)",
                      "samples per pixel")
    allow_outside: bool = option(False, "--allow-outside", "read textures outside an MTL's folder", kind="bool")
    up: str = option("auto", "--up", "which axis of an OBJ points up: y, z, or auto (default: the file's own hints: "
                     "a comment saying Z-up, a Gazebo/SDF model folder; else y)", choices=UP_CHOICES,
                     doc="which axis of an OBJ points up (a Z-up model is turned upright): `auto` reads the file's "
                         "own hints, a comment in its first lines saying Z-up / Y-up or a Gazebo / SDF model folder "
                         "(`model.sdf`, `model.config`), else y; see [mtl-semantics.md](mtl-semantics.md)")
    model: str = option("blinn-phong", "--model", "material thumbnails with the Blinn-Phong preview (default) or as "
                        "the exported USD looks (usdpreviewsurface); model thumbnails use Blinn-Phong",
                        choices=("blinn-phong", "usdpreviewsurface"),
                        doc="material thumbnails as the Blinn-Phong preview or as the exported USD looks (model "
                            "thumbnails use Blinn-Phong)")
    scheduler: str | None = _scheduler()


@dataclass(frozen=True)
class ConvertOptions(Options):
    """``mtlstudio convert`` / ``mtlstudio.to_usd`` and ``from_usd``: MTL and OBJ to USD, USD to MTL."""

    COMMAND: ClassVar[str] = "convert"
    OUTDIR_DOC: ClassVar[str] = "writes `OUTDIR/<input stem>.<format>` (`.mtl` for USD inputs)"
    format: str = option("usda", "--format", "the USD format (default usda)", choices=USD_FORMATS,
                         doc="the USD format")
    jobs: int | None = _jobs("processes (default: chosen from the batch: one for a small batch, up to the cores for "
                             "a large one)", "worker processes; by default one for a small batch (48 small assets "
                             "convert faster in one process), up to the number of cores for a large one, never more "
                             "than the inputs")
    force: bool = option(False, "--force", "overwrite existing outputs", kind="bool")
    roughness: str | None = option(None, "--roughness", "how Ns becomes roughness (default beckmann; blender for a "
                                   "file Blender wrote)", choices=ROUGHNESS_MODES,
                                   doc_default="beckmann (blender for a file Blender wrote)",
                                   doc="Ns to roughness (and back)")
    convention: str = _convention("how the maps are meant; see "
                                  "[Conventions](mtl-semantics.md#conventions-spec-and-blender)")
    scheduler: str | None = _scheduler()
    allow_outside: bool = option(False, "--allow-outside", "use textures outside an MTL's folder", kind="bool",
                                 doc="use textures outside the input's folder")
    single_sided: bool = option(False, "--single-sided", "OBJ meshes are written one-sided (default: doubleSided = "
                                "true, as OBJ has no sides and real files are wound both ways)", kind="bool",
                                doc="write OBJ meshes without `doubleSided = true` (by default every mesh is "
                                    "double-sided: OBJ has no sides, and real files are wound both ways)")
    textures: str = option("reference", "--textures", "reference: the layer names the textures where they lie "
                           "(default); copy: they are copied into OUTDIR/<stem>_textures/ so the output folder can be "
                           "moved (usdz packs them anyway)", choices=TEXTURE_MODES,
                           doc="`reference`: the layer names each texture where it lies, relative to the output "
                               "(nothing is copied; keep the output beside the inputs). `copy`: the textures are "
                               "copied into `OUTDIR/<stem>_textures/` (converted to PNG when USD readers need it) "
                               "and the layer names the copies, so `OUTDIR` can be moved or shipped on its own. "
                               "usdz packs the textures either way")


COMMAND_OPTIONS = {cls.COMMAND: cls for cls in (RenderOptions, ThumbnailOptions, ConvertOptions)}
