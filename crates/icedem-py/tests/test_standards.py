"""The closed-form standards against `icedem standard --json`."""

import json
import subprocess

import pytest

import icedem
from icedem import standards

CASES = {
    "iso_crushing": {"h": 0.5, "w": 2.0, "cr": 2.8e6},
    "korzhavin": {"h": 0.5, "d": 2.0, "sigma_c": 2.5e6, "m": 0.9, "k": 0.4},
    "croasdale": {"h": 0.5, "d": 4.0, "sigma_f": 0.6e6, "e": 5e9, "nu": 0.3, "rho_w": 1025.0,
                  "rho_i": 900.0, "alpha_deg": 45.0, "mu": 0.15, "mu_i": 0.3, "h_r": 2.0,
                  "porosity": 0.3, "theta_deg": 30.0, "phi_deg": 45.0, "cohesion": 0.0},
    "ralston": {"h": 0.5, "d": 4.0, "d_top": 1.5, "sigma_f": 0.6e6, "rho_i": 900.0,
                "alpha_deg": 45.0, "mu": 0.15, "h_ride": 0.5},
}


def cli(icedem_bin, method, args):
    flags = []
    for k, v in args.items():
        flags += [f"--{k.replace('_', '-')}", repr(v)]
    out = subprocess.run([icedem_bin, "standard", method.replace("_", "-"), *flags, "--json"],
                         check=True, capture_output=True, text=True).stdout
    return json.loads(out)


@pytest.mark.parametrize("method", sorted(CASES))
def test_every_term_as_the_cli(icedem_bin, method):
    py = getattr(standards, method)(**CASES[method])
    assert py == cli(icedem_bin, method, CASES[method])
    assert py["total_N"] > 0 and py["terms"]


def test_an_input_out_of_range_names_the_argument():
    with pytest.raises(icedem.StandardError, match="h"):
        standards.iso_crushing(h=-1.0, w=2.0, cr=2.8e6)
    with pytest.raises(TypeError):
        standards.iso_crushing(0.5, 2.0, 2.8e6)  # keyword-only
