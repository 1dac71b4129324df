#!/usr/bin/env python3
"""Sensitivity of the 3C discharge capacity to cathode porosity and tortuosity
factor, and its mesh error, for PyBaMM parameter sets (docs/cell.md).

Run:  PYBAMM_DISABLE_TELEMETRY=true /opt/calsim-venv/bin/python scripts/cell-sensitivity.py [SET ...]

Model: DFN, lumped thermal, "transport efficiency" = "tortuosity factor",
constant current 3C from 100 % SOC at 25 C to the set's lower cut-off. The
cathode is the set's own except the varied parameter (tau_e = tau_s = tau; other
domains at their Bruggeman equivalents, as calsim couples them). Prada2013 gets
the thermal data calsim's template fills in (from Marquis2019, scaled to 10 Ah).
Prints one line per run: set, mesh, eps, tau, capacity [A h], T max [C], wall [s].
"""
import os
import sys
import time

os.environ.setdefault("PYBAMM_DISABLE_TELEMETRY", "true")
import numpy as np  # noqa: E402
import pybamm  # noqa: E402


def params(name):
    p = pybamm.ParameterValues(name)
    if name == "Prada2013":
        donor = pybamm.ParameterValues("Marquis2019")
        words = ("density [kg.m-3]", "specific heat capacity", "thermal conductivity",
                 "Total heat transfer coefficient", "current collector")
        add = {k: donor[k] for k in donor.keys() if k not in p.keys() and any(w in k for w in words)}
        p.update(add, check_already_exists=False)
        n_par = 10.0 / p["Nominal cell capacity [A.h]"]
        area = p["Electrode height [m]"] * p["Electrode width [m]"]
        l_x = sum(p[k] for k in ("Negative current collector thickness [m]", "Negative electrode thickness [m]",
                                 "Separator thickness [m]", "Positive electrode thickness [m]",
                                 "Positive current collector thickness [m]"))
        add.update({"Number of electrodes connected in parallel to make a cell": n_par,
                    "Nominal cell capacity [A.h]": 10.0, "Cell volume [m3]": n_par * area * l_x,
                    "Cell cooling surface area [m2]": 2.0 * area})
        p.update(add, check_already_exists=False)
    return p


def run(name, eps, tau, npts):
    p = params(name)
    b = lambda k: p[k] if k in p.keys() else 1.5  # noqa: E731
    e_n, e_s = p["Negative electrode porosity"], p["Separator porosity"]
    p.update({
        "Positive electrode porosity": eps,
        "Positive electrode tortuosity factor (electrolyte)": tau,
        "Positive electrode tortuosity factor (electrode)": tau,
        "Negative electrode tortuosity factor (electrolyte)": e_n ** (1 - b("Negative electrode Bruggeman coefficient (electrolyte)")),
        "Negative electrode tortuosity factor (electrode)": (1 - e_n) ** (1 - b("Negative electrode Bruggeman coefficient (electrode)")),
        "Separator tortuosity factor (electrolyte)": e_s ** (1 - b("Separator Bruggeman coefficient (electrolyte)")),
    }, check_already_exists=False)
    p["Current function [A]"] = 3.0 * p["Nominal cell capacity [A.h]"]
    model = pybamm.lithium_ion.DFN({"thermal": "lumped", "transport efficiency": "tortuosity factor"})
    vp = {"x_n": npts, "x_s": npts, "x_p": npts, "r_n": npts, "r_p": npts}
    sim = pybamm.Simulation(model, parameter_values=p, var_pts=vp, solver=pybamm.IDAKLUSolver(rtol=1e-6, atol=1e-8))
    t0 = time.time()
    sol = sim.solve([0, 1800], t_interp=np.linspace(0, 1800, 200))
    q = sol["Discharge capacity [A.h]"].entries[-1]
    t = sol["Volume-averaged cell temperature [C]"].entries.max()
    return q, t, time.time() - t0


def main():
    sets = sys.argv[1:] or ["Chen2020", "Prada2013"]
    for name in sets:
        p = params(name)
        e0 = p["Positive electrode porosity"]
        b = p["Positive electrode Bruggeman coefficient (electrolyte)"]
        t0 = e0 ** (1 - b)
        runs = [(e0, t0, 20), (e0, t0, 10), (e0, t0, 40),
                (0.35, 2.0, 20), (0.30, 2.0, 20), (0.35, 2.5, 20), (0.30, 2.5, 20)]
        for eps, tau, n in runs:
            q, t, w = run(name, eps, tau, n)
            print(f"{name} mesh {n:3d} eps {eps:.3f} tau {tau:.3f}: capacity {q:.4f} A.h  T_max {t:.2f} C  ({w:.1f} s)",
                  flush=True)


if __name__ == "__main__":
    main()
