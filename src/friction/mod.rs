//! Friction homogenization: the RVE load path and the homogenized friction coefficient.

use std::path::Path;

use crate::petsc::Petsc;
use crate::scene::Scene;

/// Runs a scene and writes its results into `out`.
pub fn run_scene(petsc: &Petsc, scene: &Scene, out: &Path) -> Result<(), String> {
    let _ = (petsc, out);
    if petsc.rank() == 0 {
        println!("scene: {}", scene.title);
        for (k, v) in scene.dimensionless_groups() {
            println!("  {k:>14} = {v:.6}");
        }
    }
    Err("the RVE friction solver is not part of this build yet".into())
}
