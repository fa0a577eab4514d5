"""usdz packages and usd-core's validators."""

from __future__ import annotations

import os
import re

from mtlstudio.fileio import atomic_output
from mtlstudio.kinds import is_package


_TF_ERROR = re.compile(r"Error in '[^']*' at line \d+ in file [^:]*: '(.*?)'\s*(?=\n\s*Error in|\Z)", re.S)


def usd_message(e: Exception) -> str:
    """What a usd-core exception says, for a person: the message of its first error, without the
    C++ function, source file and line it came from."""
    from mtlstudio.mtl.lines import brief

    text = str(e).strip()
    found = [m.strip() for m in _TF_ERROR.findall(text) if m.strip()]
    if found:
        return brief(" ".join(found[0].split()), 400)  # (a corrupt crate lists every bad spec)
    lines = [ln.strip() for ln in text.splitlines() if ln.strip().strip("'")]
    return brief(lines[-1], 400) if lines else type(e).__name__


#: validators that look at what mtlstudio writes (no physics, skeletons, lights or media); the
#: usdz-package ones only for a package
_PACKAGE_ONLY = ("usdUtilsValidators:UsdzPackageValidator", "usdUtilsValidators:RootPackageValidator",
                 "usdUtilsValidators:PackageEncapsulationValidator", "usdUtilsValidators:FileExtensionValidator")
_APPLY = ("usdValidation", "usdGeomValidators", "usdShadeValidators", "usdUtilsValidators")
_CONTEXTS: dict = {}


def _context(ours: bool, package: bool):
    """The validation context, made once per process: every validator, or for a file mtlstudio
    just wrote (``ours``) those that look at what it writes (a usdz's package rules only for one)."""
    key = (ours, package and ours)  # (all of them: one context, package or not)
    ctx = _CONTEXTS.get(key)
    if ctx is None:
        from pxr import UsdValidation

        registry = UsdValidation.ValidationRegistry()
        if ours:  # chosen by their metadata, and only those loaded (loading every validator loads the
            # plugins of physics, skeletons, media...; docs/benchmarks.md, design measurements)
            names = [m.name for m in registry.GetAllValidatorMetadata() if m.name.split(":")[0] in _APPLY
                     and (package or m.name not in _PACKAGE_ONLY)]
            chosen = registry.GetOrLoadValidatorsByName(names)
        else:
            chosen = registry.GetOrLoadAllValidators()
        ctx = _CONTEXTS[key] = UsdValidation.ValidationContext(chosen)
    return ctx


def validate(path: str, *, ours: bool = False) -> list[str]:
    """usd-core's validators on a USD file: the error messages (none when it is valid).  ``ours``:
    a file mtlstudio just wrote, checked by the validators that apply to what it writes (core,
    geometry, shading, and for a usdz the package rules); ``check`` runs them all on any file."""
    from pxr import Usd

    return _errors(Usd.Stage.Open(path), _context(ours, is_package(path)))


def validate_layer(layer) -> list[str]:
    """The validators of ``validate(..., ours=True)`` on a layer in memory (a usda or usdc layer
    just saved to its own identifier, so that relative asset paths resolve where the file lies):
    the same answer without reading the file back (a usda's text parse costs more than the rest
    of a conversion)."""
    from pxr import Usd

    return _errors(Usd.Stage.Open(layer), _context(True, False))


def _errors(stage, context) -> list[str]:
    from pxr import UsdValidation

    error = UsdValidation.ValidationErrorType.Error
    return [e.GetMessage() for e in context.Validate(stage) if e.GetType() == error]


#: the time every member of a package we write is stamped with: 1980-01-01 00:00, the first a zip
#: can say (DOS date 0x0021, time 0), so that a package is byte for byte the same from run to run
ZIP_DATE, ZIP_TIME = 0x0021, 0x0000


def fix_zip_times(path: str) -> None:
    """Stamp every member of a zip file with ``ZIP_DATE`` / ``ZIP_TIME``, in place: the modification
    times of the local headers and of the central directory (fixed-size fields: no offset, size or
    CRC changes, so a usdz keeps its 64-byte alignment)."""
    import struct

    with open(path, "r+b") as f:
        data = bytearray(f.read())
        end = data.rfind(b"PK\x05\x06")
        if end < 0 or end + 22 > len(data):
            return
        count, _, start = struct.unpack_from("<HII", data, end + 10)
        at = start
        for _ in range(count):
            if data[at:at + 4] != b"PK\x01\x02":
                return  # (not a zip we understand: left as it is)
            n, m, k = struct.unpack_from("<HHH", data, at + 28)
            local = struct.unpack_from("<I", data, at + 42)[0]
            struct.pack_into("<HH", data, at + 12, ZIP_TIME, ZIP_DATE)
            if data[local:local + 4] == b"PK\x03\x04":
                struct.pack_into("<HH", data, local + 10, ZIP_TIME, ZIP_DATE)
            at += 46 + n + m + k
        f.seek(0)
        f.write(data)


def package_usdz(usd_path: str, usdz_path: str) -> None:
    """A usdz package of ``usd_path`` and the textures it references (written atomically).

    The exporter stages every texture beside the layer (``textures/``), so the package is the layer
    first and each file under the name the layer already uses (``Sdf.ZipFileWriter`` aligns them as
    the usdz spec asks); ``UsdUtils.CreateNewUsdzPackage`` would move them into numbered folders
    and warn about references it cannot resolve after doing so.  A layer that references files
    elsewhere goes through ``CreateNewUsdzPackage``."""
    from pxr import Sdf, UsdUtils

    folder = os.path.dirname(os.path.abspath(usd_path))
    _, assets, unresolved = UsdUtils.ComputeAllDependencies(usd_path)
    assets = list(assets)
    # and what the exporter staged for customData only (maps USD has no input for, the files of
    # baked maps): USD does not see those paths, but the MTL written back from the package names them
    staged = os.path.join(folder, "textures")
    seen = {os.path.realpath(a) for a in assets}
    for name in sorted(os.listdir(staged)) if os.path.isdir(staged) else ():
        path = os.path.join(staged, name)
        if os.path.isfile(path) and os.path.realpath(path) not in seen:
            assets.append(path)
    rel = [os.path.relpath(a, folder) for a in assets]
    with atomic_output(usdz_path, suffix=".usdz") as tmp:
        if unresolved or any(r.startswith("..") or os.path.isabs(r) for r in rel):
            if not UsdUtils.CreateNewUsdzPackage(usd_path, tmp):
                raise OSError(f"{usdz_path}: the usdz package could not be written")
        else:
            writer = Sdf.ZipFileWriter.CreateNew(tmp)
            writer.AddFile(usd_path, os.path.basename(usd_path))
            for a, r in zip(assets, rel):
                writer.AddFile(a, r.replace(os.sep, "/"))
            if not writer.Save():
                raise OSError(f"{usdz_path}: the usdz package could not be written")
        fix_zip_times(tmp)
