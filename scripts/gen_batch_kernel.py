"""Generate ``src/chute/core/kernels/batch_kernel.py`` from ``scripts/batch_kernel.py.in``.

The Taylor-series step of the batch kernel is the recurrence of the reduced IPM
(``V' = 1 - X V^2``, ``X'' = R_p V^2``, and the distance ``Z' = V``) unrolled on scalars to order 16, so that numba vectorizes
the loop over lanes. This script writes that unrolled body into the template and runs
``ruff format`` on the result. Run from the repository root:

    python scripts/gen_batch_kernel.py

Environment knobs used while tuning (defaults are what ships): SUM (chains|tree|chains2|chains3:
how the long sums are associated), FM (numba fastmath flags), TOL (the local error target).
"""

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

ORDER = 16
INDENT = "        "


def tree(terms):
    """Pairwise sum (a balanced tree: short dependency chains without reassociation)."""
    if len(terms) == 1:
        return terms[0]
    m = (len(terms) + 1) // 2
    left, right = tree(terms[:m]), tree(terms[m:])
    left = f"({left})" if len(terms[:m]) > 1 else left
    right = f"({right})" if len(terms[m:]) > 1 else right
    return f"{left} + {right}"


def chains(terms, c=4):
    """Sum as c interleaved multiply-add chains, then their pairwise sum: n + c - 1 operations
    after FMA contraction, dependency depth ~n/c, a fixed order (no reassociation needed)."""
    if len(terms) <= 2:
        return " + ".join(terms)
    groups = [terms[j::c] for j in range(min(c, len(terms)))]
    parts = []
    for g in groups:
        e = g[0]
        for t in g[1:]:
            e = f"({e}) + {t}" if "+" in e else f"{e} + {t}"
        parts.append(f"({e})" if len(g) > 1 else e)
    return tree(parts)


SUM = {
    "tree": tree,
    "chains": chains,
    "chains2": lambda t: chains(t, 2),
    "chains3": lambda t: chains(t, 3),
}[os.environ.get("SUM", "chains")]


def gen_step_body(with_z: bool = False):
    """The unrolled step; ``with_z`` adds the distance series (the body of _step_all_z)."""
    L = []
    L.append(f"{INDENT}v0 = b[_V + j]")
    L.append(f"{INDENT}x0 = b[_X + j]")
    L.append(f"{INDENT}d0 = b[_D + j]")
    L.append(f"{INDENT}r = b[_R + j]")
    L.append(f"{INDENT}# fmt: off")
    L.append(f"{INDENT}w0 = v0 * v0")
    L.append(f"{INDENT}p0 = x0 * w0")
    L.append(f"{INDENT}v1 = 1.0 - p0")
    L.append(f"{INDENT}x1 = d0")
    L.append(f"{INDENT}d1 = r * w0")
    L.append(f"{INDENT}tv0 = 2.0 * v0")
    for k in range(1, ORDER + 1):
        # the newest value (v_k, then w_k) enters last, through one multiply-add, so that the
        # dependency chain from one order to the next is three operations long
        old = [f"v{i} * v{k - i}" for i in range((k + 1) // 2 - 1, 0, -1)]  # oldest first
        rest = []
        if old:
            rest.append(f"2.0 * ({SUM(old)})" if len(old) > 1 else f"2.0 * {old[0]}")
        if k % 2 == 0:
            rest.append(f"v{k // 2} * v{k // 2}")
        t = f"tv0 * v{k}" + (
            f" + ({' + '.join(rest)})" if len(rest) > 1 else (f" + {rest[0]}" if rest else "")
        )
        L.append(f"{INDENT}w{k} = {t}")
        # oldest first: x_i is known once w_(i-2) is, w_(k-i) once w_(k-i) is
        mid = [f"x{i} * w{k - i}" for i in sorted(range(1, k), key=lambda i: max(k - i, i - 1.5))]
        inner = f"x{k} * w0" + (
            f" + ({SUM(mid)})" if len(mid) > 1 else (f" + {mid[0]}" if mid else "")
        )
        L.append(f"{INDENT}p{k} = x0 * w{k} + ({inner})")
        if k < ORDER:
            c = f"{1.0 / (k + 1)!r}"
            L.append(f"{INDENT}v{k + 1} = -p{k} * {c}")
            L.append(f"{INDENT}x{k + 1} = d{k} * {c}")
            L.append(f"{INDENT}d{k + 1} = r * w{k} * {c}")
    for k in range(ORDER + 1):
        o = f"{k} * LANES + j" if k else "j"
        L.append(f"{INDENT}b[_CV + {o}], b[_CX + {o}], b[_CP + {o}] = v{k}, x{k}, p{k}")
    L.append(f"{INDENT}# fmt: on")
    L.append(
        f"{INDENT}# step: STEP_FACTOR times the radius of convergence estimated from |v8/V|, |v16/V|"
    )
    L.append(f"{INDENT}iv = 1.0 / v0")
    L.append(f"{INDENT}q16 = math.sqrt(math.sqrt(math.sqrt(math.sqrt(abs(v16) * iv))))")
    L.append(f"{INDENT}q8 = math.sqrt(math.sqrt(math.sqrt(abs(v8) * iv)))")
    L.append(f"{INDENT}h = STEP_FACTOR / max(q16, q8, 1e-300)")
    L += [INDENT + x for x in GUARD.strip("\n").split("\n")]
    L.append(f"{INDENT}h = min(h, b[_TB + j] - b[_TAU + j])")
    L.append(f"{INDENT}# fmt: off")

    def horner(name):
        e = f"{name}{ORDER}"
        for k in range(ORDER - 1, -1, -1):
            e = f"({e}) * h + {name}{k}" if k < ORDER - 1 else f"{e} * h + {name}{k}"
        return e

    L.append(f"{INDENT}vn = " + horner("v"))
    L.append(f"{INDENT}xn = " + horner("x"))
    L.append(f"{INDENT}dn = " + horner("d"))
    L.append(f"{INDENT}b[_VN + j] = vn")
    L.append(f"{INDENT}b[_XN + j] = xn")
    L.append(f"{INDENT}b[_DN + j] = dn")
    if with_z:
        # distance Z = int V dtau: its series is z[k+1] = v[k] / (k+1), so Z(h) - Z(0) is the
        # integral of V's polynomial (one more Horner evaluation; the z[k] are not stored)
        e = f"v{ORDER} * {1.0 / (ORDER + 1)!r}"
        for k in range(ORDER - 1, -1, -1):
            c = f" * {1.0 / (k + 1)!r}" if k else ""
            e = f"({e}) * h + v{k}{c}" if k < ORDER - 1 else f"{e} * h + v{k}{c}"
        L.append(f"{INDENT}b[_ZN + j] = b[_Z + j] + ({e}) * h")
    e = f"{float(ORDER)!r} * p{ORDER}"
    for k in range(ORDER - 1, 0, -1):
        e = (
            f"({e}) * h + {float(k)!r} * p{k}"
            if k < ORDER - 1
            else f"{e} * h + {float(k)!r} * p{k}"
        )
    L.append(f"{INDENT}gn = " + e)
    L.append(f"{INDENT}# fmt: on")
    L += [INDENT + x for x in TAIL.strip("\n").split("\n")]
    if with_z:
        L.append(f"{INDENT}b[_Z + j] = b[_Z + j] if event else b[_ZN + j]")
    return "\n".join(L)


GUARD = """
# guard: the last three terms at that step, which cannot all be small when the coefficients
# oscillate (complex singularities), must stay below TOL; else shrink h accordingly
h2 = h * h
h4 = h2 * h2
h8 = h4 * h4
h14 = h8 * h4 * h2
err = (abs(v14) + (abs(v15) + abs(v16) * h) * h) * h14 * iv
shrink = math.sqrt(math.sqrt(math.sqrt(math.sqrt(TOL / err)))) if err > TOL else 1.0
h = h * shrink
"""

TAIL = """
b[_H + j] = h
b[_GN + j] = gn
tau = b[_TAU + j]
pos = b[_POS + j]
n_steps = b[_NS + j] + 1.0
b[_NS + j] = n_steps
# a lane with an event (end, local maximum, time bound, step budget) is finished by the
# scalar loop; the others advance here
event = (xn >= b[_XF + j]) | ((pos > 0.0) & ((gn <= 0.0) | (p1 <= 0.0)))
event = event | (tau + h >= b[_TB + j]) | (n_steps >= MAX_STEPS)
b[_EV + j] = 1.0 if event else 0.0
b[_V + j] = v0 if event else vn
b[_X + j] = x0 if event else xn
b[_D + j] = d0 if event else dn
b[_TAU + j] = tau if event else tau + h
b[_POS + j] = pos if event else (1.0 if gn > 0.0 else 0.0)
"""


HEADER = """\
# GENERATED by scripts/gen_batch_kernel.py from scripts/batch_kernel.py.in: DO NOT EDIT.
# Change the template or the generator, then run: python scripts/gen_batch_kernel.py
"""


def render() -> str:
    """The kernel module's text before ``ruff format``."""
    tmpl = (ROOT / "scripts" / "batch_kernel.py.in").read_text()
    out = HEADER + tmpl.replace("#@@STEP_BODY_Z@@", gen_step_body(with_z=True))
    out = out.replace("#@@STEP_BODY@@", gen_step_body())
    out = out.replace("STEP_FACTOR = 1e-11 ** (1.0 / ORDER)", "STEP_FACTOR = TOL ** (1.0 / ORDER)")
    out = out.replace("FASTMATH_FLAGS", os.environ.get("FM", '{"contract"}'))
    out = out.replace("TOL_VALUE", os.environ.get("TOL", "1e-10"))
    out = out.replace(
        "TOL**(1/ORDER), TOL = 1e-11", f"TOL**(1/ORDER), TOL = {os.environ.get('TOL', '1e-10')}"
    )
    if os.environ.get("NOQ8"):
        out = out.replace("max(q16, q8, 1e-300)", "max(q16, 1e-300)")
    return out


def main(target: Path | None = None) -> None:
    """Write the kernel to ``target`` (default: src/chute/core/kernels/batch_kernel.py), formatted."""
    target = target or ROOT / "src" / "chute" / "core" / "kernels" / "batch_kernel.py"
    target.write_text(render())
    config = str(ROOT / "pyproject.toml")  # the project's line length wherever target is
    cmd = [sys.executable, "-m", "ruff", "format", "-q", "--config", config, str(target)]
    subprocess.run(cmd, check=True)


if __name__ == "__main__":
    main()
