"""Model files (TOML, units in every key, angles in rad): load with validation, save.

A model file is the TOML form of :class:`~headneck.dynamics.spec.ModelSpec`::

    name = "pendulum"
    gravity_m_s2 = [0.0, 0.0, -9.81]

    [[bodies]]
    name = "bob"
    mass_kg = 1.0
    cg_m = [0.0, 0.0, -0.5]
    inertia_kg_m2 = [0.01, 0.01, 0.01]

    [[joints]]
    name = "pivot"
    type = "revolute"
    parent = "world"
    child = "bob"
    axis = [0.0, 1.0, 0.0]
    rotational_restraint = { k1_n_m_per_rad = 2.0, c_n_m_s_per_rad = 0.05 }

Errors name the file and the key (``model.toml: bodies[0].mass_kg: missing key``).
"""
from __future__ import annotations

import json
import math
import os
import tomllib
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from .spec import ModelSpec

__all__ = ["load_model", "loads_model", "dump_model", "save_model", "ModelFileError"]


class ModelFileError(ValueError):
    """A model file that cannot be read or does not validate (names the file and key)."""


#: tags of the discriminated unions (shapes, laws) and union branch names, not keys
_BRANCHES = frozenset({"sphere", "plane", "ellipsoid", "capsule", "linear", "hertz", "hunt_crossley",
                       "lankarani_nikravesh", "table", "RotRestraint", "TransRestraint"})


def _loc(loc) -> str:
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        elif part in _BRANCHES or str(part).startswith(("function-after[", "list[")):
            continue  # discriminator / union branch names
        else:
            out += ("." if out else "") + str(part)
    return out


def _format(exc: ValidationError, source: str) -> str:
    lines = []
    errs = exc.errors()
    # a restraint is one table or a list of them: when the single form has a real error, the
    # list branch's "Input should be a valid list" is noise
    real = {_loc(e["loc"]) for e in errs if e["type"] != "list_type"}
    for e in errs:
        where = _loc(e["loc"])
        if e["type"] == "list_type" and where in real:
            continue
        if e["type"] == "extra_forbidden":
            msg = "unknown key"
        elif e["type"] == "missing":
            msg = "missing entry (too few values)" if isinstance(e["loc"][-1], int) else "missing key"
        else:
            msg = e["msg"].removeprefix("Value error, ")
        lines.append(f"{source}: {where}: {msg}" if where else f"{source}: {msg}")
    # the first error first; pydantic reports union branches separately, keep them distinct
    seen, uniq = set(), []
    for ln in lines:
        if ln not in seen:
            seen.add(ln)
            uniq.append(ln)
    return "; ".join(uniq[:6]) + (f" (and {len(uniq) - 6} more)" if len(uniq) > 6 else "")


def loads_model(text: str, *, source: str = "<string>") -> ModelSpec:
    """Parse and validate a TOML model from a string."""
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ModelFileError(f"{source}: not valid TOML: {exc}") from None
    try:
        return ModelSpec.model_validate(data)
    except ValidationError as exc:
        raise ModelFileError(_format(exc, source)) from None


def load_model(path: str | os.PathLike) -> ModelSpec:
    """Read and validate a TOML model file; errors name the file and the key."""
    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"model file {str(p)!r} not found")
    return loads_model(p.read_text(encoding="utf-8"), source=str(p))


def _val(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_val(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {_val(x)}" for k, x in v.items() if x is not None) + " }"
    raise TypeError(f"cannot write {type(v).__name__} to TOML")


def dump_model(spec: ModelSpec) -> str:
    """The TOML text of ``spec`` (``loads_model(dump_model(s)) == s``)."""
    d = spec.model_dump(exclude_none=True)
    lines = []
    for k, v in d.items():
        if not isinstance(v, (list, dict)) or (isinstance(v, list) and v and not isinstance(v[0], dict)):
            lines.append(f"{k} = {_val(v)}")
    if "group_excitation" in d:
        lines.append("\n[group_excitation]")
        for k, v in d["group_excitation"].items():
            lines.append(f"{json.dumps(k)} = {_val(v)}")
    for k, v in d.items():
        if isinstance(v, list) and v and isinstance(v[0], dict):
            for item in v:
                lines.append(f"\n[[{k}]]")
                for kk, vv in item.items():
                    if vv is not None:
                        lines.append(f"{kk} = {_val(vv)}")
    return "\n".join(lines) + "\n"


def save_model(spec: ModelSpec, path: str | os.PathLike) -> Path:
    """Write ``spec`` as a TOML model file (atomic replace); returns the path."""
    p = Path(path)
    tmp = p.with_suffix(p.suffix + ".tmp")
    tmp.write_text(dump_model(spec), encoding="utf-8")
    os.replace(tmp, p)
    return p
