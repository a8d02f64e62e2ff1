//! Writes the generated models of the scaling benchmark as URDF files into a directory, for the
//! Pinocchio side of `benches/scaling/run.sh`; prints one `NAME=FILE[:ff]` argument per model
//! (`:ff` = load with a free-flyer root).
//!
//!     cargo run -p rcf-dynamics --example scaling_urdfs -- DIR

#[path = "../benches/common/scaling_models.rs"]
mod scaling_models;

use std::path::PathBuf;

fn main() -> std::io::Result<()> {
    let dir = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| ".".to_string()));
    std::fs::create_dir_all(&dir)?;
    for s in scaling_models::scaling_models() {
        let file = dir.join(format!("{}.urdf", s.name));
        std::fs::write(&file, &s.urdf)?;
        println!("{}={}{}", s.name, file.display(), if s.floating { ":ff" } else { "" });
    }
    Ok(())
}
