//! `icedem standard`: closed-form design-standard ice loads with every term shown (SPEC §6).
//!
//! Each subcommand maps its flags (SI units, angles in degrees) onto the plain input struct of
//! the library method in `icedem::standards`, and prints the breakdown as text or JSON.

use anyhow::Result;
use icedem::standards::{self, Breakdown};

/// Which closed-form method, with its inputs (SI units; angles in degrees).
#[derive(clap::Subcommand)]
pub enum Method {
    /// ISO 19906:2010 A.8.2.4.3 global crushing on a vertical structure.
    IsoCrushing {
        /// Ice thickness h [m].
        #[arg(long, allow_negative_numbers = true, value_parser = crate::flags::standard_input)]
        h: f64,
        /// Structure width at the waterline w [m].
        #[arg(long, allow_negative_numbers = true, value_parser = crate::flags::standard_input)]
        w: f64,
        /// Ice strength coefficient C_R [Pa] (regionally 1–3 MPa).
        #[arg(long, allow_negative_numbers = true, value_parser = crate::flags::standard_input)]
        cr: f64,
    },
    /// Korzhavin's formula for vertical structures (IEC 61400-3).
    Korzhavin {
        /// Ice thickness h [m].
        #[arg(long, allow_negative_numbers = true, value_parser = crate::flags::standard_input)]
        h: f64,
        /// Structure width at the waterline D [m].
        #[arg(long, allow_negative_numbers = true, value_parser = crate::flags::standard_input)]
        d: f64,
        /// Uniaxial compressive strength σc [Pa].
        #[arg(long, allow_negative_numbers = true, value_parser = crate::flags::standard_input)]
        sigma_c: f64,
        /// Shape factor m [-] (0.9 circular, 1.0 flat).
        #[arg(long, allow_negative_numbers = true, value_parser = crate::flags::standard_input)]
        m: f64,
        /// Contact factor k [-] (about 0.3–0.5).
        #[arg(long, allow_negative_numbers = true, value_parser = crate::flags::standard_input)]
        k: f64,
    },
    /// Croasdale 2D method for sloping structures (ISO 19906 A.8.2.4.4; Croasdale & Cammaert 1994).
    Croasdale {
        /// Ice thickness h [m].
        #[arg(long, allow_negative_numbers = true, value_parser = crate::flags::standard_input)]
        h: f64,
        /// Structure width at the waterline D [m].
        #[arg(long, allow_negative_numbers = true, value_parser = crate::flags::standard_input)]
        d: f64,
        /// Flexural strength σf [Pa].
        #[arg(long, allow_negative_numbers = true, value_parser = crate::flags::standard_input)]
        sigma_f: f64,
        /// Young's modulus of the ice E [Pa].
        #[arg(long, allow_negative_numbers = true, value_parser = crate::flags::standard_input)]
        e: f64,
        /// Poisson's ratio ν [-].
        #[arg(long, allow_negative_numbers = true, value_parser = crate::flags::standard_input)]
        nu: f64,
        /// Water density ρw [kg/m³].
        #[arg(long, allow_negative_numbers = true, value_parser = crate::flags::standard_input)]
        rho_w: f64,
        /// Ice density ρi [kg/m³].
        #[arg(long, allow_negative_numbers = true, value_parser = crate::flags::standard_input)]
        rho_i: f64,
        /// Slope angle α from horizontal [°].
        #[arg(long, allow_negative_numbers = true, value_parser = crate::flags::standard_input)]
        alpha_deg: f64,
        /// Ice–structure friction μ [-].
        #[arg(long, allow_negative_numbers = true, value_parser = crate::flags::standard_input)]
        mu: f64,
        /// Ice–ice friction μi [-].
        #[arg(long, allow_negative_numbers = true, value_parser = crate::flags::standard_input)]
        mu_i: f64,
        /// Rubble height hr [m].
        #[arg(long, allow_negative_numbers = true, value_parser = crate::flags::standard_input)]
        h_r: f64,
        /// Rubble porosity e [-].
        #[arg(long, allow_negative_numbers = true, value_parser = crate::flags::standard_input)]
        porosity: f64,
        /// Rubble angle θ from horizontal [°].
        #[arg(long, allow_negative_numbers = true, value_parser = crate::flags::standard_input)]
        theta_deg: f64,
        /// Rubble friction angle φ [°].
        #[arg(long, allow_negative_numbers = true, value_parser = crate::flags::standard_input)]
        phi_deg: f64,
        /// Rubble cohesion c [Pa].
        #[arg(long, allow_negative_numbers = true, value_parser = crate::flags::standard_input)]
        cohesion: f64,
        /// Gravity g [m/s²].
        #[arg(long, default_value_t = standards::G, allow_negative_numbers = true, value_parser = crate::flags::standard_input)]
        g: f64,
    },
    /// Ralston (1977) plastic-limit load on a cone (IEC 61400-3).
    Ralston {
        /// Ice thickness h [m].
        #[arg(long, allow_negative_numbers = true, value_parser = crate::flags::standard_input)]
        h: f64,
        /// Cone diameter at the waterline D [m].
        #[arg(long, allow_negative_numbers = true, value_parser = crate::flags::standard_input)]
        d: f64,
        /// Cone top diameter D_T [m].
        #[arg(long, allow_negative_numbers = true, value_parser = crate::flags::standard_input)]
        d_top: f64,
        /// Flexural strength σf [Pa].
        #[arg(long, allow_negative_numbers = true, value_parser = crate::flags::standard_input)]
        sigma_f: f64,
        /// Ice density ρi [kg/m³].
        #[arg(long, allow_negative_numbers = true, value_parser = crate::flags::standard_input)]
        rho_i: f64,
        /// Cone angle α from horizontal [°].
        #[arg(long, allow_negative_numbers = true, value_parser = crate::flags::standard_input)]
        alpha_deg: f64,
        /// Ice–structure friction μ [-].
        #[arg(long, allow_negative_numbers = true, value_parser = crate::flags::standard_input)]
        mu: f64,
        /// Ride-up ice thickness hR [m].
        #[arg(long, allow_negative_numbers = true, value_parser = crate::flags::standard_input)]
        h_ride: f64,
        /// Gravity g [m/s²].
        #[arg(long, default_value_t = standards::G, allow_negative_numbers = true, value_parser = crate::flags::standard_input)]
        g: f64,
    },
}

/// `icedem standard <method> …`: a closed-form design-standard ice load.
#[derive(clap::Args)]
pub struct StandardArgs {
    #[command(subcommand)]
    pub method: Method,
    /// Print `{"method", "terms", "total_N"}` as JSON instead of text.
    #[arg(long, global = true)]
    pub json: bool,
}

/// Compute the chosen method; invalid inputs are errors naming the flag.
pub fn compute(method: &Method) -> Result<Breakdown, standards::StandardError> {
    match *method {
        Method::IsoCrushing { h, w, cr } => {
            standards::iso_crushing(&standards::IsoCrushingInput { h, w, cr })
        }
        Method::Korzhavin {
            h,
            d,
            sigma_c,
            m,
            k,
        } => standards::korzhavin(&standards::KorzhavinInput {
            h,
            d,
            sigma_c,
            m,
            k,
        }),
        Method::Croasdale {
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
        } => standards::croasdale(&standards::CroasdaleInput {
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
        Method::Ralston {
            h,
            d,
            d_top,
            sigma_f,
            rho_i,
            alpha_deg,
            mu,
            h_ride,
            g,
        } => standards::ralston(&standards::RalstonInput {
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
    }
}

/// The text form: `key = value unit  (description)` per term, then the total.
pub fn format_text(b: &Breakdown) -> String {
    let mut s = String::new();
    for t in &b.terms {
        s.push_str(&format!(
            "{} = {} {}  ({})\n",
            t.key, t.value, t.unit, t.description
        ));
    }
    s.push_str(&format!(
        "total = {} N ({:.3} MN)\n",
        b.total,
        b.total / 1e6
    ));
    s
}

/// Run `icedem standard`.
pub fn run(args: &StandardArgs) -> Result<()> {
    let b = compute(&args.method)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&b.to_json())?);
    } else {
        print!("{}", format_text(&b));
    }
    Ok(())
}
