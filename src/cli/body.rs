//! `hauv body [SCENARIO] [--json]`: the combined body a run would use.

use std::path::PathBuf;

use serde_json::{Value, json};

use crate::base::error::{Error, Result};
use crate::base::math::{Matrix6, Vector3};
use crate::scenario::{self, Body, Scenario};

/// Arguments of `hauv body`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Example:\n  hauv body scenarios/paper-trajectory.toml --json")]
pub struct BodyArgs {
    /// Scenario file (default: the built-in paper-trajectory scenario).
    pub scenario: Option<PathBuf>,
    /// Overrides.
    #[command(flatten)]
    pub set: crate::cli::output_args::SetArgs,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

fn mat(m: &Matrix6) -> Value {
    Value::Array((0..6).map(|i| Value::Array((0..6).map(|j| json!(m[(i, j)])).collect())).collect())
}

fn v3(v: &Vector3) -> Value {
    json!([v.x, v.y, v.z])
}

/// The body report as JSON (keys `mass`, `weight`, `buoyancy`, `r_bg`, `r_bb`, `M_RB`, `M_A`,
/// `D_L`, `D_Q`, plus `inertia_o`, `parts`, `parameters`).
pub fn body_json(s: &Scenario) -> Value {
    let m = s.body.model();
    let mut v = json!({
        "scenario": s.name,
        "mass": m.mass,
        "weight": m.weight,
        "buoyancy": m.buoyancy,
        "r_bg": v3(&m.r_g),
        "r_bb": v3(&m.r_b),
        "M_RB": mat(&m.m_rb),
        "M_A": mat(&m.hydro.added_mass),
        "D_L": mat(&m.hydro.linear_damping),
        "D_Q": mat(&m.hydro.quadratic_damping),
        "restoring_stiffness_roll_pitch": m.r_g.z * m.weight - m.r_b.z * m.buoyancy,
        "parameters": s.params.to_vec(),
    });
    if let Body::Composed { body, file, .. } = &s.body {
        v["parameter_file"] = json!(file.display().to_string());
        v["coupling"] = json!(body.coupling);
        v["parts"] = Value::Array(
            body.parts
                .iter()
                .map(|p| {
                    json!({
                        "name": p.name, "kind": p.kind, "mass": p.mass,
                        "weight": p.weight, "buoyancy": p.buoyancy,
                        "position": v3(&p.pose.position),
                    })
                })
                .collect(),
        );
    }
    v
}

fn fmt_mat(name: &str, m: &Matrix6) -> String {
    let mut s = format!("{name} =\n");
    for i in 0..6 {
        s.push_str("  [");
        for j in 0..6 {
            s.push_str(&format!("{:>11.4}", m[(i, j)]));
        }
        s.push_str(" ]\n");
    }
    s
}

/// The body report as text.
pub fn body_text(s: &Scenario) -> String {
    let m = s.body.model();
    let mut out = format!("combined body of `{}` (body axes x fwd, y stbd, z down; about O)\n", s.name);
    if let Body::Composed { body, file, .. } = &s.body {
        out.push_str(&format!(
            "parts from {} ({} couplings):\n",
            file.display(),
            crate::cli::file_name(&body.coupling)
        ));
        for p in &body.parts {
            out.push_str(&format!(
                "  {:<10} {:<12} m = {:>8.2} kg  W - B = {:>8.2} N  at ({:.3}, {:.3}, {:.3}) m\n",
                p.name,
                crate::cli::file_name(&p.kind),
                p.mass,
                p.weight - p.buoyancy,
                p.pose.position.x,
                p.pose.position.y,
                p.pose.position.z
            ));
        }
    }
    out.push_str(&format!(
        "mass {:.3} kg, W {:.2} N, B {:.2} N, W - B {:.2} N\nCG r_bg = ({:.4}, {:.4}, {:.4}) m, CB r_bb = ({:.4}, {:.4}, {:.4}) m\n",
        m.mass, m.weight, m.buoyancy, m.weight - m.buoyancy, m.r_g.x, m.r_g.y, m.r_g.z, m.r_b.x, m.r_b.y, m.r_b.z
    ));
    out.push_str(&fmt_mat("M_RB", &m.m_rb));
    out.push_str(&fmt_mat("M_A", &m.hydro.added_mass));
    out.push_str(&fmt_mat("D_L", &m.hydro.linear_damping));
    out.push_str(&fmt_mat("D_Q (D_Q(nu) = D_Q diag(|nu|))", &m.hydro.quadratic_damping));
    out
}

/// Refuse a combined body with a non-finite number: the JSON and the text would show it as null
/// or NaN, and neither is a result (`hauv body` and the Python package's `hauv.body`).
pub fn check_body(s: &Scenario) -> Result<()> {
    let m = s.body.model();
    crate::base::finite::check_finite(&(
        (m.mass, m.weight, m.buoyancy, m.r_g.as_slice(), m.r_b.as_slice()),
        (m.m_rb.as_slice(), m.hydro.added_mass.as_slice()),
        (m.hydro.linear_damping.as_slice(), m.hydro.quadratic_damping.as_slice()),
    ))
    .map_err(|e| Error::NonFinite { what: format!("scenario `{}`: the combined body: {e}", s.name) })
}

/// Run `hauv body`.
pub fn execute(args: &BodyArgs) -> Result<()> {
    let s = scenario::load_or_default_with(args.scenario.as_deref(), &args.set.overrides()?)?;
    crate::cli::print_warnings(&s);
    check_body(&s)?;
    if args.json {
        let text = serde_json::to_string_pretty(&body_json(&s))
            .map_err(|e| Error::Output { what: "body JSON".into(), reason: e.to_string() })?;
        crate::outln!("{text}");
    } else {
        crate::out!("{}", body_text(&s));
    }
    Ok(())
}
