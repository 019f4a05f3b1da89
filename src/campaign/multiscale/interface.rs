//! The interface law of a scale: the finer scale's μ(p, v) table on the contact of its RVE.

use std::path::Path;

use crate::scene::{FrictionLawSpec, OutsidePolicy, Scene, TableInterpolation};

/// Sets the contact of `scene` to slide with the friction law of the table file `table`
/// (absolute, so that the scale's stored scene finds it from any folder), interpolated by
/// monotone cubics of `μ·p` in `(ln p, ln v)`, held at its edge values beyond its range.
pub fn set_table_law(scene: &mut Scene, table: &Path) -> Result<(), String> {
    let file = std::fs::canonicalize(table)
        .map_err(|e| format!("the interface table {}: {e}", table.display()))?;
    scene.contact.friction = Some(FrictionLawSpec::Table {
        file,
        outside: OutsidePolicy::Clamp,
        interpolation: TableInterpolation::MonotoneCubic,
    });
    Ok(())
}
