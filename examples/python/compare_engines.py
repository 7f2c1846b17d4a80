"""Both engines on one scenario, the gap between them, and a controller of your own.

    python examples/python/compare_engines.py [OUT.png]

Runs the first 20 s of ``bounded-orientation`` on the ideal and the physical engine in lockstep,
plots the physical-minus-ideal gap of the arm's distance to its path and of each joint, then
runs the paper's law (19) written here in numpy as the arm's controller on both engines of
``paper-orientation`` and compares it with the built-in law. Needs numpy and matplotlib.
"""

import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import dnmm  # noqa: E402


def law_19(scenario):
    """u = K_l⁻¹ (−Λ e), e = (l_m, θ̃_m): the paper's law with orientation."""
    lam = np.array(scenario["arm.controller.lambda_per_s"])

    def law(obs):
        k = np.array(obs["k_l"])
        e = np.array([obs["l_m_arm"], obs["theta_m_err_rad"]])
        u = np.linalg.solve(k, -lam @ e)
        return float(u[0]), float(u[1])

    return law


def main(out="compare_engines.png"):
    run = dnmm.run("bounded-orientation", engine="both", duration=20)
    ideal, physical = run["ideal"], run["physical"]
    t = ideal["t"]
    fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
    top.plot(t, 1e3 * (physical["l_m"] - ideal["l_m"]))
    top.set_ylabel("physical − ideal l_m (mm)")
    for j in range(1, len(dnmm.Scenario.load("bounded-orientation")["arm.link_lengths_m"]) + 1):
        bottom.plot(t, 1e3 * (physical[f"q{j}"] - ideal[f"q{j}"]), label=f"θ{j}")
    bottom.set_ylabel("physical − ideal joint (mrad)")
    bottom.set_xlabel("t (s)")
    bottom.legend()
    fig.tight_layout()
    fig.savefig(out)
    print(f"bounded-orientation, 20 s: final l_m ideal {ideal['l_m'][-1]:+.2e} m, physical {physical['l_m'][-1]:+.2e} m; figure in {out}")

    s = dnmm.Scenario.load("paper-orientation", set={"simulation.duration_s": 5})
    built_in = dnmm.run(s)
    mine = dnmm.run(s, arm=law_19(s))
    for engine in ("ideal", "physical"):
        gap = np.max(np.abs(mine[engine]["l_m"] - built_in[engine]["l_m"]))
        print(f"paper-orientation, 5 s, {engine}: law (19) in Python against the built-in law: max |Δl_m| = {gap:.1e} m")


if __name__ == "__main__":
    main(*sys.argv[1:2])
