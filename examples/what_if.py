"""What changes if ...? One canopy, several design and deployment changes, side by side.

Run:  python examples/what_if.py

Each row changes one thing from the paper's Sabre 150 reference deployment and reports the IPM's
slider-descent peak. How each change enters the model:
- heavier slider: Eq. 7 gives K proportional to 1 / m_slider, so doubling the slider halves K;
- heavier jumper: W (and the mass W/g) in Eq. 1, and v0 through Eq. 8;
- higher drop zone: rho from the ICAO standard atmosphere, in Eqs. 1, 7 (K proportional to rho)
  and 8;
- slower early pressurization: a longer t_ep lowers v0 (Eq. 8);
- Sabre 120: the catalog's K and Sigma_f for it, with the reference's v_ff, t_ep and the paper's
  Sigma0 of 20 ft^2 for it; a nominal scaled opening (shorter t_ep, so a higher v0) is what
  `chute size-scaling` computes.
"""

from typing import Any

from chute import api
from chute.catalog import get_canopy
from chute.simulation import Simulation

K150 = get_canopy("Sabre 150").k
CASES: dict[str, dict[str, Any]] = {
    "reference (Sabre 150, 205 lbf, 4000 ft)": {},
    "slider twice as heavy (K / 2, Eq. 7)": {"k": K150 / 2},
    "jumper 250 lbf": {"weight": "250 lbf"},
    "drop zone at 8000 ft (K x rho ratio)": {"altitude": "8000 ft"},
    "t_ep 1.5 s instead of 1.18 s": {"t_ep": "1.5 s"},
    "Sabre 120 (catalog)": {"canopy": "Sabre 120"},
}


def simulate(**kw: Any) -> Simulation:
    """The IPM (``api.simulate``'s default model) for one case."""
    sim = api.simulate(model="ipm", **kw)
    assert isinstance(sim, Simulation)
    return sim


def main() -> None:
    base_rho = simulate().inputs.params.density
    print(
        f"{'case':<42}{'v0 [ft/s]':>10}{'a_max [g]':>11}{'t_max [s]':>11}{'t_f [s]':>9}{'R_p':>8}"
    )
    for name, kw in CASES.items():
        if "altitude" in kw:  # K is proportional to rho (Eq. 7): carry the density change into K
            rho = simulate(altitude=kw["altitude"]).inputs.params.density
            kw = {**kw, "k": K150 * rho / base_rho}
        s = simulate(**kw)
        sol, p = s.solution, s.inputs.params
        print(
            f"{name:<42}{p.v0 / 0.3048:>10.1f}{sol.a_max_g:>11.2f}{sol.t_max_s:>11.3f}"
            f"{sol.t_f_s:>9.3f}{sol.r_p:>8.0f}"
        )


if __name__ == "__main__":
    main()
