//! Elastic materials in physical units and the hyperelastic energy of a plane-stress sheet.
//!
//! A material is Young's modulus E (Pa), Poisson's ratio ν (0 ≤ ν < 0.5), density ρ (kg/m³)
//! and the sheet's thickness t (m, out of the plane). The strain energy density per unit of rest
//! area is the stable neo-Hookean energy of Smith et al. (2018) in two dimensions,
//!
//!   Ψ(F) = t · [ μ/2 (‖F‖² − 2) + λ'/2 (J − α)² ],   λ' = λ + μ,   α = 1 + μ/λ',
//!
//! with μ = E / (2(1 + ν)) and λ = Eν / (1 − ν²) the plane-stress Lamé parameters: the rest
//! state is free of stress, the linearised energy is exactly plane-stress linear elasticity
//! (μ, λ), and the energy stays smooth through J = 0, so a triangle driven through inversion is
//! pushed back instead of producing a singularity.

/// An elastic material and the thickness of the sheet made of it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Young's modulus E, pascals.
    pub young: f64,
    /// Poisson's ratio ν, 0 ≤ ν < 0.5.
    pub poisson: f64,
    /// Density ρ, kg/m³.
    pub density: f64,
    /// Thickness t out of the plane, metres.
    pub thickness: f64,
}

/// Why a material cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MaterialError {
    /// A value out of its range.
    #[error("{what} {value}: it must be {range}")]
    Range {
        /// Which (its flag).
        what: &'static str,
        /// What was given.
        value: f64,
        /// What it must be.
        range: &'static str,
    },
    /// A preset that does not exist.
    #[error("no material named '{name}' (one of {})", Material::PRESETS.iter().map(|p| p.0).collect::<Vec<_>>().join(", "))]
    Unknown {
        /// The name given.
        name: String,
    },
}

impl Default for Material {
    /// Rubber, 2 mm thick.
    fn default() -> Material {
        Material::preset("rubber").expect("rubber is a preset")
    }
}

impl Material {
    /// The named presets: (name, E in Pa, ν, ρ in kg/m³, thickness in m). Values are typical
    /// handbook figures for soft materials at room temperature.
    pub const PRESETS: [(&'static str, f64, f64, f64, f64); 6] = [
        ("rubber", 2.0e6, 0.45, 1100.0, 0.002),
        ("gel", 5.0e4, 0.45, 1000.0, 0.005),
        ("leather", 2.0e7, 0.4, 900.0, 0.002),
        ("cardboard", 1.0e9, 0.3, 700.0, 0.001),
        ("steel-sheet", 2.0e11, 0.3, 7850.0, 0.0005),
        ("cloth", 5.0e6, 0.3, 300.0, 0.0005),
    ];

    /// The preset `name` (see [`Material::PRESETS`]).
    ///
    /// ```
    /// use warpmorph_core::physics::Material;
    /// let rubber = Material::preset("rubber").unwrap();
    /// assert_eq!((rubber.young, rubber.poisson), (2.0e6, 0.45));
    /// assert!(Material::preset("jelly-bean").is_err());
    /// ```
    pub fn preset(name: &str) -> Result<Material, MaterialError> {
        Material::PRESETS
            .iter()
            .find(|p| p.0 == name)
            .map(|&(_, young, poisson, density, thickness)| Material {
                young,
                poisson,
                density,
                thickness,
            })
            .ok_or_else(|| MaterialError::Unknown { name: name.into() })
    }

    /// Refuses values out of range: E > 0, 0 ≤ ν < 0.5, ρ > 0, t > 0, all finite.
    ///
    /// ```
    /// use warpmorph_core::physics::Material;
    /// let m = Material { poisson: 0.5, ..Material::default() };
    /// assert!(m.check().is_err());
    /// assert!(Material::default().check().is_ok());
    /// ```
    pub fn check(&self) -> Result<(), MaterialError> {
        let range = |what, value: f64, ok: bool, range| {
            if ok && value.is_finite() {
                Ok(())
            } else {
                Err(MaterialError::Range { what, value, range })
            }
        };
        range(
            "--young",
            self.young,
            self.young > 0.0,
            "a number of pascals above 0",
        )?;
        range(
            "--poisson",
            self.poisson,
            (0.0..0.5).contains(&self.poisson),
            "from 0 up to (not including) 0.5",
        )?;
        range(
            "--density",
            self.density,
            self.density > 0.0,
            "a number of kg/m³ above 0",
        )?;
        range(
            "--thickness",
            self.thickness,
            self.thickness > 0.0,
            "a number of metres above 0",
        )
    }

    /// The shear modulus μ = E / (2(1 + ν)).
    pub fn mu(&self) -> f64 {
        self.young / (2.0 * (1.0 + self.poisson))
    }

    /// The plane-stress Lamé λ = Eν / (1 − ν²).
    pub fn lambda(&self) -> f64 {
        self.young * self.poisson / (1.0 - self.poisson * self.poisson)
    }

    /// The energy's constants per unit of rest area: (t·μ, t·λ', α).
    pub(crate) fn energy_constants(&self) -> Energy {
        let (mu, lambda) = (self.mu(), self.lambda());
        let lam = lambda + mu;
        Energy {
            mu: self.thickness * mu,
            lam: self.thickness * lam,
            alpha: 1.0 + mu / lam,
        }
    }
}

/// The stable neo-Hookean energy's constants, thickness folded in (per unit of rest area).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Energy {
    pub mu: f64,
    pub lam: f64,
    pub alpha: f64,
}

/// A 2 x 2 matrix, row by row: [[a, b], [c, d]] is [a, b, c, d].
pub(crate) type M2 = [f64; 4];

fn det(f: &M2) -> f64 {
    f[0] * f[3] - f[1] * f[2]
}

/// ∂J/∂F: [[d, −c], [−b, a]].
fn cof(f: &M2) -> M2 {
    [f[3], -f[2], -f[1], f[0]]
}

fn ddot(a: &M2, b: &M2) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]
}

impl Energy {
    /// Ψ(F), zero at rest (F = I).
    pub fn density(&self, f: &M2) -> f64 {
        let j = det(f) - self.alpha;
        let rest = 1.0 - self.alpha;
        0.5 * self.mu * (ddot(f, f) - 2.0) + 0.5 * self.lam * (j * j - rest * rest)
    }

    /// The first Piola–Kirchhoff stress P = ∂Ψ/∂F = μF + λ'(J − α) cof F.
    pub fn stress(&self, f: &M2) -> M2 {
        let k = self.lam * (det(f) - self.alpha);
        let c = cof(f);
        [
            self.mu * f[0] + k * c[0],
            self.mu * f[1] + k * c[1],
            self.mu * f[2] + k * c[2],
            self.mu * f[3] + k * c[3],
        ]
    }

    /// The stress's derivative in the direction dF: μ dF + λ'(cof F : dF) cof F + λ'(J − α) cof dF.
    pub fn stress_derivative(&self, f: &M2, df: &M2) -> M2 {
        let c = cof(f);
        let cd = cof(df);
        let a = self.lam * ddot(&c, df);
        let k = self.lam * (det(f) - self.alpha);
        [
            self.mu * df[0] + a * c[0] + k * cd[0],
            self.mu * df[1] + a * c[1] + k * cd[1],
            self.mu * df[2] + a * c[2] + k * cd[2],
            self.mu * df[3] + a * c[3] + k * cd[3],
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rest_is_free_of_stress_and_the_stress_is_the_energys_gradient() {
        let e = Material::default().energy_constants();
        assert!(e
            .stress(&[1.0, 0.0, 0.0, 1.0])
            .iter()
            .all(|v| v.abs() < 1e-9));
        let f = [1.1, 0.2, -0.05, 0.9];
        let p = e.stress(&f);
        for k in 0..4 {
            let mut fp = f;
            fp[k] += 1e-6;
            let mut fm = f;
            fm[k] -= 1e-6;
            let num = (e.density(&fp) - e.density(&fm)) / 2e-6;
            assert!(
                (num - p[k]).abs() < 1e-4 * p[k].abs().max(1.0),
                "{k}: {num} vs {}",
                p[k]
            );
        }
        let df = [0.3, -0.1, 0.2, 0.05];
        let dp = e.stress_derivative(&f, &df);
        let fp: M2 = std::array::from_fn(|k| f[k] + 1e-6 * df[k]);
        let fm: M2 = std::array::from_fn(|k| f[k] - 1e-6 * df[k]);
        let (sp, sm) = (e.stress(&fp), e.stress(&fm));
        for k in 0..4 {
            let num = (sp[k] - sm[k]) / 2e-6;
            assert!((num - dp[k]).abs() < 1e-4 * dp[k].abs().max(1.0), "{k}");
        }
    }

    #[test]
    fn small_strains_are_plane_stress_linear_elasticity() {
        // Uniaxial stress σ in x: ε_x = σ/E, ε_y = −ν σ/E; the energy density σ²/(2E) · t.
        let m = Material {
            young: 1e6,
            poisson: 0.3,
            density: 1000.0,
            thickness: 0.01,
        };
        let e = m.energy_constants();
        let s = 1e2;
        let f = [1.0 + s / m.young, 0.0, 0.0, 1.0 - m.poisson * s / m.young];
        let p = e.stress(&f);
        assert!(
            (p[0] / m.thickness - s).abs() < 1e-3 * s,
            "{}",
            p[0] / m.thickness
        );
        assert!(
            (p[3] / m.thickness).abs() < 1e-3 * s,
            "{}",
            p[3] / m.thickness
        );
        let want = s * s / (2.0 * m.young) * m.thickness;
        assert!((e.density(&f) - want).abs() < 1e-3 * want);
    }
}
