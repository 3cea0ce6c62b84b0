//! `icedem.standards`: the closed-form design-standard loads of `icedem standard`, each
//! returning the dict `icedem standard --json` prints: `{"method", "terms", "total_N"}`.
//! Inputs in SI units, angles in degrees, as the CLI's flags (here keyword arguments).

use icedem::standards::{self as st, Breakdown, StandardError};
use pyo3::prelude::*;

use crate::convert::json_to_py;
use crate::errors::StandardError as PyStandardError;

/// The dict of a breakdown, or `icedem.StandardError` naming the argument at fault (the
/// CLI's `--sigma-f` is the keyword `sigma_f`).
fn answer(py: Python<'_>, r: Result<Breakdown, StandardError>) -> PyResult<Py<PyAny>> {
    match r {
        Ok(b) => json_to_py(py, &b.to_json()),
        Err(e) => {
            let argument = e
                .flag
                .split('/')
                .map(|f| f.trim_start_matches('-').replace('-', "_"))
                .collect::<Vec<_>>()
                .join("/");
            let err = PyStandardError::new_err(format!("{argument}: {}", e.message));
            err.value(py).setattr("argument", argument)?;
            Err(err)
        }
    }
}

/// ISO 19906:2010 A.8.2.4.3 global crushing on a vertical structure: thickness `h` [m],
/// width `w` [m], ice strength coefficient `cr` [Pa].
#[pyfunction]
#[pyo3(signature = (*, h, w, cr))]
pub fn iso_crushing(py: Python<'_>, h: f64, w: f64, cr: f64) -> PyResult<Py<PyAny>> {
    answer(py, st::iso_crushing(&st::IsoCrushingInput { h, w, cr }))
}

/// Korzhavin's formula (IEC 61400-3): thickness `h` [m], width `d` [m], compressive strength
/// `sigma_c` [Pa], shape factor `m` [-], contact factor `k` [-].
#[pyfunction]
#[pyo3(signature = (*, h, d, sigma_c, m, k))]
pub fn korzhavin(
    py: Python<'_>,
    h: f64,
    d: f64,
    sigma_c: f64,
    m: f64,
    k: f64,
) -> PyResult<Py<PyAny>> {
    answer(
        py,
        st::korzhavin(&st::KorzhavinInput {
            h,
            d,
            sigma_c,
            m,
            k,
        }),
    )
}

/// Croasdale's 2D method for sloping structures (ISO 19906 A.8.2.4.4).
#[pyfunction]
#[pyo3(signature = (*, h, d, sigma_f, e, nu, rho_w, rho_i, alpha_deg, mu, mu_i, h_r, porosity, theta_deg, phi_deg, cohesion, g = st::G))]
#[allow(clippy::too_many_arguments)]
pub fn croasdale(
    py: Python<'_>,
    h: f64,
    d: f64,
    sigma_f: f64,
    e: f64,
    nu: f64,
    rho_w: f64,
    rho_i: f64,
    alpha_deg: f64,
    mu: f64,
    mu_i: f64,
    h_r: f64,
    porosity: f64,
    theta_deg: f64,
    phi_deg: f64,
    cohesion: f64,
    g: f64,
) -> PyResult<Py<PyAny>> {
    answer(
        py,
        st::croasdale(&st::CroasdaleInput {
            h,
            d,
            sigma_f,
            e,
            nu,
            rho_w,
            rho_i,
            alpha_deg,
            mu,
            mu_i,
            h_r,
            porosity,
            theta_deg,
            phi_deg,
            cohesion,
            g,
        }),
    )
}

/// Ralston's (1977) plastic-limit load on a cone (IEC 61400-3).
#[pyfunction]
#[pyo3(signature = (*, h, d, d_top, sigma_f, rho_i, alpha_deg, mu, h_ride, g = st::G))]
#[allow(clippy::too_many_arguments)]
pub fn ralston(
    py: Python<'_>,
    h: f64,
    d: f64,
    d_top: f64,
    sigma_f: f64,
    rho_i: f64,
    alpha_deg: f64,
    mu: f64,
    h_ride: f64,
    g: f64,
) -> PyResult<Py<PyAny>> {
    answer(
        py,
        st::ralston(&st::RalstonInput {
            h,
            d,
            d_top,
            sigma_f,
            rho_i,
            alpha_deg,
            mu,
            h_ride,
            g,
        }),
    )
}
