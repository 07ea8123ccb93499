"""A small TOML writer for configs read with tomllib (tables, arrays of tables, inline
tables inside arrays, strings, numbers, booleans), and dotted-path edits of such documents."""

import json
import math
import re


def _key(k):
    return k if re.fullmatch(r"[A-Za-z0-9_-]+", k) else json.dumps(k)


def _value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ValueError(f"cannot write the non-finite number {v} to TOML")
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False)  # a valid TOML basic string
    if _is_table_array(v):  # one inline table per line reads better in a config
        return "[\n" + "".join(f"  {_value(x)},\n" for x in v) + "]"
    if isinstance(v, list):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{_key(k)} = {_value(x)}" for k, x in v.items()) + " }"
    raise ValueError(f"cannot write {type(v).__name__} {v!r} to TOML")


def _is_table_array(v):
    return isinstance(v, list) and v and all(isinstance(x, dict) for x in v)


def _emit(doc, prefix, lines):
    """Plain keys first, then sub-tables; arrays of tables become [[name]] blocks only at the
    top level (inline tables deeper down, as the configs' `gauges` and `boundaries`)."""
    top = prefix == ""
    block = {k for k, v in doc.items() if top and _is_table_array(v)}
    for k, v in doc.items():
        if not isinstance(v, dict) and k not in block:
            lines.append(f"{_key(k)} = {_value(v)}")
    for k, v in doc.items():
        name = f"{prefix}.{_key(k)}" if prefix else _key(k)
        if isinstance(v, dict):
            lines += ["", f"[{name}]"]
            _emit(v, name, lines)
    for k in block:
        for item in doc[k]:
            lines += ["", f"[[{_key(k)}]]"]
            for ik, iv in item.items():
                lines.append(f"{_key(ik)} = {_value(iv)}")


def dumps(doc):
    """TOML text of a document (as tomllib returns it). Arrays of tables at the top level
    become [[name]] blocks; deeper ones are written inline."""
    lines = []
    _emit(doc, "", lines)
    return "\n".join(lines).lstrip("\n") + "\n"


_STEP = re.compile(r"^([A-Za-z0-9_-]+)(?:\[(\d+)\])?$")


def set_path(doc, path, value):
    """Set `value` at a dotted path: "charge.explosive_diameter", "holes.direction" (every
    element of the array of tables `holes`), "holes[1].delay" (one element). Intermediate
    tables must exist; errors name the path."""
    steps = path.split(".")
    targets = [doc]
    for depth, step in enumerate(steps):
        m = _STEP.match(step)
        if not m:
            raise ValueError(f"{path}: bad path step {step!r}")
        name, index = m.group(1), m.group(2)
        last = depth == len(steps) - 1
        nxt = []
        for t in targets:
            if not isinstance(t, dict):
                raise ValueError(f"{path}: {step!r} is not inside a table")
            if last and index is None:
                t[name] = value
                continue
            if name not in t:
                raise ValueError(f"{path}: no key {name!r} in the config")
            child = t[name]
            if index is not None:
                if not isinstance(child, list) or int(index) >= len(child):
                    raise ValueError(f"{path}: {name} has no element {index}")
                if last:
                    child[int(index)] = value
                    continue
                child = child[int(index)]
            nxt.extend(child if isinstance(child, list) else [child])
        targets = nxt
    return doc
