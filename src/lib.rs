//! # rubberfric
//!
//! Computational homogenization of hysteretic rubber friction on rough rigid surfaces.
//!
//! A representative volume element (RVE) of finite-strain viscoelastic rubber, discretized with
//! NURBS isogeometric analysis, is pressed onto a rigid analytic surface and slid over it; mortar
//! contact couples the two. The macroscopic friction coefficient `μ = ⟨F_T⟩/⟨F_N⟩` follows from the
//! period-averaged contact forces in steady sliding.
//!
//! The modules are layers, declared below bottom-up: a module uses only modules declared before
//! it (`tests/architecture.rs` reads this order from the `pub mod` lines and fails on an import
//! from a later module, outside `#[cfg(test)]` code).
//!
//! | module | job |
//! |---|---|
//! | [`random`] | seeded pseudo-random numbers (SplitMix64): reproducible distortions, fuzzing, random phases |
//! | [`scene`] | versioned TOML scenes: schema, parsing, validation, errors naming file/line/field |
//! | [`iga`] | knot vectors, B-spline/NURBS bases, patches, quadrature, DOF spaces, element values |
//! | [`material`] | constitutive laws: `P(F)`, `A = ∂P/∂F`, history (Neo-Hookean, Simo viscoelasticity) |
//! | [`output`] | atomic file writes, the output-folder lock, CSV, plots (SVG, and PNG through a raster of their own) |
//! | [`assembly`] | the one element loop, insertion sinks (CSR, dense, owned rows), the nonlinear-system and Newton traits |
//! | [`roughness`] | the `[roughness]` section: self-affine and measured (CSV) spectra, FFT, harmonics per scale |
//! | [`dma`] | Prony series fitted from DMA data: reader, WLF shift (given or fitted), non-negative regularized fit, report |
//! | [`theory`] | analytic hysteresis friction of a spectrum: Persson (2D and 1D), Klüppel–Heinrich |
//! | [`contact`] | rigid analytic surfaces, closest-point gaps, mortar weighted gaps, enforcement, the face integrator, the friction law μ(p, v) and its tables |
//! | [`mechanics`] | the finite-strain solid element kernel (standard, F-bar, mixed u/p) and a dense verification Newton |
//! | [`petsc`] | thin, safe binding of PETSc: RAII `Vec`/`Mat`/`KSP`/`SNES`, `Result` errors, the SNES adapter, solver defaults |
//! | [`rve`] | the scene resolved once ([`rve::RveSpec`]), the RVE discretization, its nonlinear problem, the contact profile |
//! | [`selfcheck`] | solver self-check (Bratu through SNES) |
//! | [`friction`] | the load path: stepper with cutback and Uzawa updates, steady sliding, observers, homogenization of μ |
//! | [`estimate`] | the error budget of μ: time integration, transient, contact, spatial, and the target error |
//! | [`report`] | what a run writes: `result.json`, time series, profiles, plots, VTK, checkpoint files |
//! | [`campaign`] | the commands' work: a run with its companions, sweeps, friction tables, the multiscale recursion |
//! | [`cli`] | the command line: arguments, PETSc's options, dispatch |
//! | [`testing`] | verification support for tests: seeded generator, finite-difference Jacobian checks |
//!
//! Physics modules (`iga`, `assembly`, `material`, `contact`, `mechanics`, `rve`) know nothing about
//! PETSc; below the campaign layer nothing takes a scene as a whole, only the description
//! [`rve::RveSpec`] resolved from it once. Formulas are documented in `docs/theory.md`.

// In layer order, bottom-up (one group per module, so that formatting keeps the order).
pub mod random;

pub mod scene;

pub mod iga;

pub mod material;

pub mod output;

pub mod assembly;

pub mod roughness;

pub mod dma;

pub mod theory;

pub mod contact;

pub mod mechanics;

pub mod petsc;

pub mod rve;

pub mod selfcheck;

pub mod friction;

pub mod estimate;

pub mod report;

pub mod campaign;

pub mod cli;

pub mod testing;
