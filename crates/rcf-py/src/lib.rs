//! Python bindings of rcf (the module `rcf._rcf`, re-exported by the Python package `rcf`):
//!
//! - [`dynamics`]: `Model` — RNEA, CRBA, ABA, frame placements and Jacobians, centre of mass;
//! - [`control`]: `Controller`, `Measurement`, `Output`, `Status` — the RCF controller, usable with
//!   any simulator or robot;
//! - [`sim`]: `Sim` — rcf's simulator with its sensors, ground truth and pushes;
//! - [`scenario`]: `run_scenario` — a scenario file's run log as NumPy arrays;
//! - [`env`](mod@env): `TrotCore`, `VecTrot` — the closed loop as a reinforcement-learning environment
//!   (the Gymnasium wrapper is `rcf.gym.TrotEnv`), stepped in parallel with the GIL released.
//!
//! Arrays go in as anything NumPy turns into float64 and come out as new NumPy arrays; shapes are
//! checked and a wrong one raises `ValueError` naming the argument, the expected and the found
//! shape. The Rust crates' errors become `ValueError` (bad input) or `RuntimeError` (a failed
//! step) with their message.

use pyo3::prelude::*;

mod arrays;
pub mod control;
pub mod dynamics;
pub mod env;
mod options;
pub mod scenario;
pub mod sim;

/// The native module.
#[pymodule]
fn _rcf(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<dynamics::Model>()?;
    m.add_class::<control::Controller>()?;
    m.add_class::<control::Measurement>()?;
    m.add_class::<control::Output>()?;
    m.add_class::<control::Status>()?;
    m.add_class::<sim::Sim>()?;
    m.add_class::<env::TrotCore>()?;
    m.add_class::<env::VecTrot>()?;
    m.add_function(wrap_pyfunction!(scenario::run_scenario, m)?)?;
    m.add_function(wrap_pyfunction!(dynamics::hyq_urdf, m)?)?;
    m.add("OBSERVATION_SIZE", env::OBS)?;
    m.add("ACTION_SIZE", env::ACT)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
