//! Axial stiffness of a boom cylinder held by its valves: the two locked oil columns in parallel,
//! in series with the piston rod (notes/domain.md §1.4; docs/theory.md, "Linkage").
//!
//! Assumptions, each chosen because the data to do better is not in boom.toml:
//! - Both chambers are closed at the cylinder (load-holding or counterbalance valves on the
//!   cylinder, as on concrete-pump booms), so each column holds its mass of oil; the dead
//!   volumes are the oil between the piston and those valves at full retraction (cap side) or
//!   full extension (rod side), including any hose in between.
//! - The oil is linear with one effective bulk modulus β (entrained air and hose swelling folded
//!   into β; notes/domain.md suggests 1.0 GPa, range 0.7–1.5 GPa).
//! - The rod is an axial bar from the piston to the rod-eye pin; the barrel, the mounts and the
//!   pins are rigid next to the oil.

/// A differential cylinder. Lengths and areas in model units (m), moduli in Pa for SI models.
#[derive(Debug, Clone, PartialEq)]
pub struct Cylinder {
    /// Piston (bore) diameter.
    pub bore: f64,
    /// Rod diameter.
    pub rod: f64,
    /// Pin-to-pin length fully retracted.
    pub retracted_length: f64,
    /// Maximum extension: pin-to-pin lengths run from `retracted_length` to
    /// `retracted_length + stroke`.
    pub stroke: f64,
    /// Cap-side oil volume at full retraction (dead volume and hose to the valve).
    pub dead_volume_cap: f64,
    /// Rod-side oil volume at full extension (dead volume and hose to the valve).
    pub dead_volume_rod: f64,
    /// Effective oil bulk modulus β.
    pub bulk_modulus: f64,
    /// Young's modulus of the rod (steel: 2.1e11 Pa).
    pub rod_modulus: f64,
    /// Rod length from piston to rod-eye pin at full retraction; it grows with the extension.
    pub rod_length_retracted: f64,
}

/// The stiffness of a cylinder at one length, with its two parts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CylinderStiffness {
    /// β (A₁²/V₁ + A₂²/V₂): both locked columns, in parallel.
    pub oil: f64,
    /// E A_rod / l_rod.
    pub rod: f64,
    /// Oil in series with the rod: 1/k = 1/k_oil + 1/k_rod.
    pub total: f64,
}

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CylinderError {
    #[error("cylinder: {field} must be {expected}, got {value}")]
    Invalid {
        field: &'static str,
        expected: &'static str,
        value: f64,
    },
    #[error("cylinder: length {length} is outside its stroke, {min} to {max} pin to pin")]
    OutOfStroke { length: f64, min: f64, max: f64 },
}

impl Cylinder {
    fn check(&self) -> Result<(), CylinderError> {
        let positive = [
            ("bore", self.bore),
            ("retracted_length", self.retracted_length),
            ("stroke", self.stroke),
            ("bulk_modulus", self.bulk_modulus),
            ("rod_modulus", self.rod_modulus),
            ("rod_length_retracted", self.rod_length_retracted),
        ];
        for (field, value) in positive {
            if !(value > 0.0 && value.is_finite()) {
                return Err(CylinderError::Invalid {
                    field,
                    expected: "positive",
                    value,
                });
            }
        }
        for (field, value) in [
            ("dead_volume_cap", self.dead_volume_cap),
            ("dead_volume_rod", self.dead_volume_rod),
        ] {
            if !(value >= 0.0 && value.is_finite()) {
                return Err(CylinderError::Invalid {
                    field,
                    expected: "zero or positive",
                    value,
                });
            }
        }
        if !(self.rod > 0.0 && self.rod < self.bore) {
            return Err(CylinderError::Invalid {
                field: "rod",
                expected: "positive and smaller than the bore",
                value: self.rod,
            });
        }
        Ok(())
    }

    /// The stiffness along the cylinder axis at pin-to-pin `length` (the linkage's stroke L).
    ///
    /// With extension s = length − retracted_length: V₁ = A₁ s + V₁₀, V₂ = A₂ (stroke − s) + V₂₀,
    /// A₁ = π/4 bore², A₂ = π/4 (bore² − rod²), l_rod = rod_length_retracted + s. A column with
    /// no oil (zero dead volume at an end of stroke) is rigid, and the rod alone remains.
    pub fn stiffness(&self, length: f64) -> Result<CylinderStiffness, CylinderError> {
        self.check()?;
        let (min, max) = (self.retracted_length, self.retracted_length + self.stroke);
        if !(length >= min && length <= max) {
            return Err(CylinderError::OutOfStroke { length, min, max });
        }
        let s = length - min;
        let quarter_pi = std::f64::consts::FRAC_PI_4;
        let a_cap = quarter_pi * self.bore * self.bore;
        let a_rod_side = quarter_pi * (self.bore * self.bore - self.rod * self.rod);
        let v_cap = a_cap * s + self.dead_volume_cap;
        let v_rod = a_rod_side * (self.stroke - s) + self.dead_volume_rod;
        // A²/0 = ∞ in IEEE arithmetic, and 1/∞ = 0 below: an empty column is rigid.
        let oil = self.bulk_modulus * (a_cap * a_cap / v_cap + a_rod_side * a_rod_side / v_rod);
        let rod =
            self.rod_modulus * quarter_pi * self.rod * self.rod / (self.rod_length_retracted + s);
        Ok(CylinderStiffness {
            oil,
            rod,
            total: 1.0 / (1.0 / oil + 1.0 / rod),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cylinder() -> Cylinder {
        Cylinder {
            bore: 0.2,
            rod: 0.14,
            retracted_length: 2.1,
            stroke: 1.5,
            dead_volume_cap: 0.0,
            dead_volume_rod: 0.0,
            bulk_modulus: 1.4e9,
            rod_modulus: 2.1e11,
            rod_length_retracted: 1.2,
        }
    }

    #[test]
    fn an_empty_column_leaves_the_rod() {
        let k = cylinder().stiffness(2.1).unwrap();
        assert_eq!(k.oil, f64::INFINITY);
        assert_eq!(k.total, k.rod);
    }

    #[test]
    fn a_rod_as_wide_as_the_bore_is_refused() {
        let c = Cylinder {
            rod: 0.2,
            ..cylinder()
        };
        let err = c.stiffness(2.5).unwrap_err();
        assert_eq!(
            err.to_string(),
            "cylinder: rod must be positive and smaller than the bore, got 0.2"
        );
    }
}
