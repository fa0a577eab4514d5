"""The machinery of the options model (``options.py``): an ``Opt`` per dataclass field, the
values checked once (``coerce``), the command line declared from the fields (``add_arguments``),
the API's signatures (``signature``) and docs/cli.md's tables (``table``).  Nothing here imports
numpy, GL or USD."""

from __future__ import annotations

import dataclasses
import inspect
import math
import operator
from typing import ClassVar

from mtlstudio.errors import MtlstudioError

LIGHT_SYNTAX = ("directional:X,Y,Z[:R,G,B] | point:X,Y,Z[:R,G,B[:KC,KL,KQ]] | "
                "spot:X,Y,Z:DX,DY,DZ[:R,G,B[:INNER,OUTER[:KC,KL,KQ]]], each optionally :id=F:is=F")
NONE = "none"  # --light none: no direct light at all; --env none: no environment
ENV = "env"  # --ambient env: Ia from the environment; --background env
BACKGROUNDS = ("transparent", "env", "grey")
CAMERAS = ("asset", "auto")  # --camera asset: a USD asset's own camera; auto: the three-quarter framing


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
        self.kind = kind  # str | int | float | bool | vec3 | lights | ambient | background | camera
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
    value = list(value or ())
    if any(isinstance(v, str) and v.strip().lower() == NONE for v in value):
        if len(value) > 1:
            raise OptionError(name, flag, f": '{NONE}' (no direct light) cannot be combined with other lights")
        return ()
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
    if o.kind == "ambient":  # R,G,B or env
        return ENV if isinstance(value, str) and value.strip().lower() == ENV else _vec3(value, name, o.flag)
    if o.kind == "background":  # env | grey | transparent | R,G,B
        if isinstance(value, str) and value.strip().lower() in BACKGROUNDS:
            return value.strip().lower()
        if isinstance(value, str) and "," not in value:
            raise OptionError(name, o.flag, f"must be one of {', '.join(BACKGROUNDS)} or R,G,B, got {value!r}")
        rgb = _vec3(value, name, o.flag)
        if min(rgb) < 0:
            raise OptionError(name, o.flag, f"colour components must be 0 or more, got {value!r}")
        return rgb
    if o.kind == "camera":  # asset | auto | X,Y,Z
        if isinstance(value, str) and value.strip().lower() in CAMERAS:
            return value.strip().lower()
        if isinstance(value, str) and "," not in value:
            raise OptionError(name, o.flag, f"must be {', '.join(CAMERAS)} or X,Y,Z, got {value!r}")
        return _vec3(value, name, o.flag)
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
