"""Write `generated/`: C source and header (jinja2 templates), serialized CasADi function, manifest.

Output is deterministic (sorted keys, no timestamps), so `generate --check` can compare bytes.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import casadi as ca
import jinja2
import sympy as sp

import symrotor
from symrotor.derive import derivation_hash, symbolic_element
from symrotor.derive.source_hash import inputs_hash
from symrotor.generate.derivations import derivation_hashes
from symrotor.generate.element_function import ElementFunction, kernel_functions, operation_count
from symrotor.generate.lanes import LANES, lanes_body, structural_nonzeros, work_size
from symrotor.paths import templates_dir, write_atomic
from symrotor.spec import KERNELS, ElementSpec

MANIFEST_FILE = "manifest.json"


def kernel_files(name: str) -> dict[str, str]:
    """The generated files of kernel `name`: C source, header, serialized CasADi Function."""
    return {"c": f"{name}.c", "h": f"{name}.h", "casadi": f"{name}.casadi"}


def _environment() -> jinja2.Environment:
    env = jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(templates_dir())),
        undefined=jinja2.StrictUndefined,
        trim_blocks=True,
        lstrip_blocks=True,
        keep_trailing_newline=True,
    )
    env.filters["split_lines"] = str.splitlines
    return env


def _render_kernel(
    spec: ElementSpec, ef: ElementFunction, env: jinja2.Environment, source_hash: str
) -> tuple[dict, dict[str, bytes]]:
    """(manifest entry, files) of one kernel; `source_hash`: its derivation's."""
    f = ef.function
    names = kernel_files(spec.name)
    cg = ca.CodeGenerator(names["c"], {"casadi_int": "long long int", "verbose": False})
    cg.add(f)
    ops = operation_count(f)
    context = {
        "symrotor_version": symrotor.__version__,
        "sympy_version": sp.__version__,
        "casadi_version": ca.__version__,
        "derivation_hash": source_hash,
        "function_name": spec.name,
        "macro": spec.name.upper(),
        "kernel_doc": spec.doc,
        "params": [{"name": p.name, "unit": p.unit, "doc": p.doc} for p in spec.inputs],
        "outputs": list(spec.output_names),
        "ndof": spec.ndof,
        "nnz_out": f.nnz_out(0),
        "ops": ops,
        "n_cse": ef.n_cse,
        "lanes": LANES,
        "element_dofs": [f"{d}{k}" for k in range(1, spec.nodes + 1) for d in spec.node_dofs],
        "groups": [f"{g} = {' + '.join(members)}" for g, members in spec.groups.items() if len(members) > 1],
        "lane_vars": [f"w{i}" for i in range(work_size(f))],
    }
    context["sparse"] = structural_nonzeros(f)
    context["zero_outputs"] = sum(f.nnz_out(i) for i in range(f.n_out())) - len(context["sparse"])
    context["lane_body"] = lanes_body(f, f.n_in())
    files = {
        names["c"]: env.get_template("element.c.jinja")
        .render(context, file_name=names["c"], template="element.c.jinja", casadi_code=cg.dump())
        .encode(),
        names["h"]: env.get_template("element.h.jinja")
        .render(context, file_name=names["h"], template="element.h.jinja")
        .encode(),
        names["casadi"]: f.serialize().encode(),
    }
    n = spec.ndof
    entry = {
        "name": spec.name,
        "doc": spec.doc,
        "derivative": None if spec.derivative is None else {"of": spec.derivative[0], "wrt": list(spec.derivative[1])},
        "files": names,
        "inputs": context["params"],
        "outputs": [
            {"name": o.name, "shape": [n, n], "order": "column-major", "group": o.group, "symmetry": o.symmetry}
            for o in spec.outputs
        ],
        "operations": ops,
        "cse_temporaries": ef.n_cse,
        "batch_entry": f"{spec.name}_batch(long long n, const double* params, double* out)",
        "sparse_entry": f"{spec.name}_batch_sparse(long long n, const double* params, double* out)",
        "sparse_layout": {
            "count": len(context["sparse"]),
            "order": f"by output, then column-major position (index = {n} col + row)",
            "output": [k for k, _ in context["sparse"]],
            "index": [i for _, i in context["sparse"]],
        },
    }
    return entry, files


def render() -> dict[str, bytes]:
    """All generated files by name, as bytes: every registered kernel (spec.KERNELS) and the manifest."""
    env = _environment()
    files: dict[str, bytes] = {}
    kernels = {}
    hashes = derivation_hashes()
    for name, ef in kernel_functions(symbolic_element()).items():
        kernels[name], kernel_data = _render_kernel(KERNELS[name], ef, env, hashes[KERNELS[name].derivation])
        files.update(kernel_data)
    manifest = {
        "generator": f"symrotor {symrotor.__version__}",
        "derivation_hash": derivation_hash(),
        "derivations": hashes,
        "inputs_hash": inputs_hash(),
        "versions": {"sympy": sp.__version__, "casadi": ca.__version__},
        "kernels": kernels,
        "files": {name: hashlib.sha256(data).hexdigest() for name, data in sorted(files.items())},
    }
    files[MANIFEST_FILE] = (json.dumps(manifest, indent=2, sort_keys=True) + "\n").encode()
    return files


def write(directory: Path) -> list[str]:
    """Regenerate into `directory`; returns the names of the files written."""
    files = render()
    directory.mkdir(parents=True, exist_ok=True)
    for name, data in files.items():
        write_atomic(directory / name, data)
    return sorted(files)


_CHECKED: dict[str, dict[str, bytes]] = {}  # the inputs' hashes -> the files rendered for a check


def check(directory: Path) -> list[str]:
    """Names of files in `directory` that differ from a fresh generation (empty = up to date).
    The generation is rendered once per process and inputs (`inputs_hash`: the spec, derive/,
    generate/ and the templates; and each derivation's own source hash), so a second check of
    another folder compares bytes only."""
    stale = []
    key = json.dumps([inputs_hash(), derivation_hashes()], sort_keys=True)
    if key not in _CHECKED:
        _CHECKED.clear()
        _CHECKED[key] = render()
    for name, data in _CHECKED[key].items():
        p = directory / name
        if not p.exists() or p.read_bytes() != data:
            stale.append(name)
    return stale
