"""Write `generated/`: C source and header (jinja2 templates), serialized CasADi function, manifest.

Output is deterministic (sorted keys, no timestamps), so `generate --check` can compare bytes.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from pathlib import Path

import casadi as ca
import jinja2
import sympy as sp

import symrotor
from symrotor.derive import derivation_hash, symbolic_element
from symrotor.derive import symbols as S
from symrotor.derive.compose import OUTPUTS
from symrotor.derive.source_hash import inputs_hash
from symrotor.generate.element_function import FUNCTION_NAME, build, operation_count
from symrotor.generate.lanes import LANES, lanes_body, structural_nonzeros, work_size
from symrotor.paths import templates_dir
from symrotor.spec import ELEMENT

C_FILE = f"{FUNCTION_NAME}.c"
H_FILE = f"{FUNCTION_NAME}.h"
SERIALIZED_FILE = f"{FUNCTION_NAME}.casadi"
MANIFEST_FILE = "manifest.json"


def _environment() -> jinja2.Environment:
    return jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(templates_dir())),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
    )


def render() -> dict[str, bytes]:
    """All generated files by name, as bytes."""
    el = symbolic_element()
    ef = build(el)
    f = ef.function
    cg = ca.CodeGenerator(C_FILE, {"casadi_int": "long long int", "verbose": False})
    cg.add(f)
    ops = operation_count(f)
    context = {
        "symrotor_version": symrotor.__version__,
        "sympy_version": sp.__version__,
        "casadi_version": ca.__version__,
        "derivation_hash": derivation_hash(),
        "function_name": FUNCTION_NAME,
        "params": [{"name": n, "unit": u, "doc": d} for n, u, d in S.INPUTS],
        "outputs": list(OUTPUTS),
        "nnz_out": f.nnz_out(0),
        "ops": ops,
        "n_cse": ef.n_cse,
        "sz_arg": f.sz_arg(),
        "sz_res": f.sz_res(),
        "sz_iw": f.sz_iw(),
        "sz_w": f.sz_w(),
        "lanes": LANES,
        "element_dofs": [f"{d}{k}" for k in (1, 2) for d in ELEMENT.node_dofs],
        "groups": [f"{g} = {' + '.join(names)}" for g, names in ELEMENT.groups.items() if len(names) > 1],
        "lane_vars": [f"w{i}" for i in range(work_size(f))],
    }
    context["sparse"] = structural_nonzeros(f)
    context["zero_outputs"] = sum(f.nnz_out(i) for i in range(f.n_out())) - len(context["sparse"])
    context["lane_body"] = lanes_body(f, f.n_in())
    env = _environment()
    files = {
        C_FILE: env.get_template("element.c.jinja")
        .render(context, file_name=C_FILE, template="element.c.jinja", casadi_code=cg.dump())
        .encode(),
        H_FILE: env.get_template("element.h.jinja")
        .render(context, file_name=H_FILE, template="element.h.jinja")
        .encode(),
        SERIALIZED_FILE: f.serialize().encode(),
    }
    manifest = {
        "generator": f"symrotor {symrotor.__version__}",
        "derivation_hash": derivation_hash(),
        "inputs_hash": inputs_hash(),
        "versions": {"sympy": sp.__version__, "casadi": ca.__version__},
        "function": {
            "name": FUNCTION_NAME,
            "inputs": context["params"],
            "outputs": [{"name": o, "shape": [10, 10], "order": "column-major"} for o in OUTPUTS],
            "operations": ops,
            "cse_temporaries": ef.n_cse,
            "batch_entry": f"{FUNCTION_NAME}_batch(long long n, const double* params, double* out)",
            "sparse_entry": f"{FUNCTION_NAME}_batch_sparse(long long n, const double* params, double* out)",
            "sparse_layout": {
                "count": len(context["sparse"]),
                "order": "by output, then column-major position (index = 10 col + row)",
                "output": [k for k, _ in context["sparse"]],
                "index": [i for _, i in context["sparse"]],
            },
        },
        "files": {name: hashlib.sha256(data).hexdigest() for name, data in sorted(files.items())},
    }
    files[MANIFEST_FILE] = (json.dumps(manifest, indent=2, sort_keys=True) + "\n").encode()
    return files


def write_atomic(path: Path, data: bytes) -> None:
    """Write bytes to `path` through a temporary file in the same folder and a rename."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.")
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write(directory: Path) -> list[str]:
    """Regenerate into `directory`; returns the names of the files written."""
    files = render()
    for name, data in files.items():
        write_atomic(directory / name, data)
    return sorted(files)


def check(directory: Path) -> list[str]:
    """Names of files in `directory` that differ from a fresh generation (empty = up to date)."""
    stale = []
    for name, data in render().items():
        p = directory / name
        if not p.exists() or p.read_bytes() != data:
            stale.append(name)
    return stale
