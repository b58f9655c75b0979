//! The quasi-static forces of the concrete on the pipe in the two stages of a pumping period
//! (papers/000 §3, equations 14–28), and the pressures along the route.
//!
//! Sign conventions: u is the unit flow direction of a segment; g = (0, 0, −g₀) is gravity, so
//! g·u is the gravity component along the flow (negative in a riser). Every force returned is the
//! force ON THE PIPE (the paper writes most of them on the concrete; the pipe gets the reaction).

use super::route::Route;
use nalgebra::Vector3;

/// Standard gravity g₀ (m/s²); gravity points along −Z (design.md, "Units and frames").
pub const GRAVITY: f64 = 9.80665;

/// The concrete and the pump operating point the stage forces depend on (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StageInput {
    /// Pumping pressure p_in at the pump, pumping stage (Pa).
    pub pressure: f64,
    /// Volume flow Q during the pumping stage (m³/s).
    pub flow_rate: f64,
    /// Density ρ (kg/m³).
    pub density: f64,
    /// Adhesion coefficient K1 (Pa).
    pub k1: f64,
    /// Velocity coefficient K2 (Pa·s/m).
    pub k2: f64,
}

/// Forces on the pipe at every route vertex and the concrete pressure there, for one stage.
#[derive(Debug, Clone, PartialEq)]
pub struct Stage {
    /// Per vertex: the elbow force plus half the wall friction of each adjacent segment (N).
    pub forces: Vec<Vector3<f64>>,
    /// Per vertex: the concrete pressure, clamped at zero (Pa).
    pub pressures: Vec<f64>,
}

/// Both stages of a route.
#[derive(Debug, Clone, PartialEq)]
pub struct StageForces {
    /// Plug-flow velocity v = Q/A of every segment during the pumping stage (m/s).
    pub velocities: Vec<f64>,
    pub pumping: Stage,
    pub reversing: Stage,
    /// The outlet pressure of the pumping-stage march with no clamping anywhere (Pa): p_in less
    /// every segment's friction loss plus its gravity head. It checks p_in against the route: the
    /// outlet is open, so a consistent p_in gives about zero; negative means p_in cannot push the
    /// concrete through, positive that the route needs less than p_in.
    pub outlet_pressure: f64,
}

/// Both stages for `route` (see the module documentation for the signs).
pub fn stage_forces(route: &Route, input: &StageInput) -> StageForces {
    let segments = route.segments();
    let n = segments.len();
    let g = Vector3::new(0.0, 0.0, -GRAVITY);
    let rho = input.density;
    let velocities: Vec<f64> = segments
        .iter()
        .map(|s| input.flow_rate / s.area())
        .collect();

    // Pumping stage. Eq. (15) with dV/dt = 0 (quasi-static, eq. 18) divided by A:
    // p_out = p_in − (2L/r)(K1 + K2 v) + ρ (g·u) L, marched from the pump. Eq. (16)/(17): the
    // pressure passes an elbow unchanged (see docs/theory.md for the reducer case).
    let mut p_pump = vec![0.0; n + 1];
    p_pump[0] = input.pressure.max(0.0);
    let mut outlet_pressure = input.pressure;
    // Wall friction on the pipe, eq. (20): 2πrL(K1 + K2 v) along the flow (the reaction of the
    // friction that holds the concrete back).
    let mut friction_pump = Vec::with_capacity(n);
    for (i, s) in segments.iter().enumerate() {
        let v = velocities[i];
        let drop = 2.0 * s.length / s.radius * (input.k1 + input.k2 * v)
            - rho * g.dot(&s.direction) * s.length;
        p_pump[i + 1] = (p_pump[i] - drop).max(0.0);
        outlet_pressure -= drop;
        let wall = 2.0 * std::f64::consts::PI * s.radius * s.length * (input.k1 + input.k2 * v);
        friction_pump.push(s.direction * wall);
    }

    // Reversing stage, eq. (23)–(27): v = 0, marched back from the open outlet (p = 0). Static
    // friction of the wall on the concrete along the flow, eq. (26):
    // F_f = −sign(g·u) min(2πrLK1, |ρA(g·u)L|), and eq. (27): F_in = F_out − F_f − ρA(g·u)L.
    let mut p_rev = vec![0.0; n + 1];
    let mut friction_rev = vec![Vector3::zeros(); n];
    for i in (0..n).rev() {
        let s = &segments[i];
        let a = s.area();
        let gu = g.dot(&s.direction);
        let weight_along = rho * a * gu * s.length;
        let adhesion = 2.0 * std::f64::consts::PI * s.radius * s.length * input.k1;
        // sign(0) = 0: a horizontal pipe needs no static friction.
        let sign = if gu > 0.0 {
            1.0
        } else if gu < 0.0 {
            -1.0
        } else {
            0.0
        };
        let f_wall = -sign * adhesion.min(weight_along.abs());
        p_rev[i] = ((p_rev[i + 1] * a - f_wall - weight_along) / a).max(0.0);
        // On the pipe: the reaction of the wall's force on the concrete.
        friction_rev[i] = -s.direction * f_wall;
    }

    let vertex_forces = |elbow: &dyn Fn(usize) -> Vector3<f64>, friction: &[Vector3<f64>]| {
        (0..=n)
            .map(|k| {
                let mut f = if k > 0 && k < n {
                    elbow(k)
                } else {
                    Vector3::zeros()
                };
                if k > 0 {
                    f += friction[k - 1] * 0.5;
                }
                if k < n {
                    f += friction[k] * 0.5;
                }
                f
            })
            .collect::<Vec<_>>()
    };
    // Elbow between segment k − 1 (in) and k (out), eq. (21)–(22) on the concrete; on the pipe
    // F = (p A_in + ρ A_in v_in²) u_in − (p A_out + ρ A_out v_out²) u_out, which is
    // (pA + ρAv²)(u_in − u_out) for equal radii.
    let pumping_elbow = |k: usize| {
        let (si, so) = (&segments[k - 1], &segments[k]);
        let (ai, ao) = (si.area(), so.area());
        let (vi, vo) = (velocities[k - 1], velocities[k]);
        si.direction * (p_pump[k] * ai + rho * ai * vi * vi)
            - so.direction * (p_pump[k] * ao + rho * ao * vo * vo)
    };
    // Eq. (28) on the concrete, F_c = F_in (u2 − u1); on the pipe p (A_in u_in − A_out u_out).
    let reversing_elbow = |k: usize| {
        let (si, so) = (&segments[k - 1], &segments[k]);
        (si.direction * si.area() - so.direction * so.area()) * p_rev[k]
    };
    let pumping = Stage {
        forces: vertex_forces(&pumping_elbow, &friction_pump),
        pressures: p_pump,
    };
    let reversing = Stage {
        forces: vertex_forces(&reversing_elbow, &friction_rev),
        pressures: p_rev,
    };
    StageForces {
        velocities,
        pumping,
        reversing,
        outlet_pressure,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn input(pressure: f64, flow_rate: f64) -> StageInput {
        StageInput {
            pressure,
            flow_rate,
            density: 2400.0,
            k1: 120.0,
            k2: 220.0,
        }
    }

    #[test]
    fn too_low_a_pump_pressure_clamps_and_reports_the_shortfall() {
        // 100 m horizontal at Q = 0.02 m³/s (v = 1.62975 m/s): the loss (2L/r)(K1 + K2 v)
        // = 3200·478.545 = 1 531 344 Pa exceeds p_in = 1 MPa.
        let route = Route::bare(
            &[
                Vector3::zeros(),
                Vector3::new(50.0, 0.0, 0.0),
                Vector3::new(100.0, 0.0, 0.0),
            ],
            &[0.0625],
        )
        .unwrap();
        let s = stage_forces(&route, &input(1e6, 0.02));
        let v = 0.02 / (std::f64::consts::PI * 0.0625 * 0.0625);
        let loss = 3200.0 * (120.0 + 220.0 * v);
        assert!((s.outlet_pressure - (1e6 - loss)).abs() < 1e-6);
        assert!(s.outlet_pressure < -5e5);
        assert_eq!(s.pumping.pressures[2], 0.0);
        assert!((s.pumping.pressures[1] - (1e6 - loss / 2.0)).abs() < 1e-6);
    }

    #[test]
    fn downhill_pipe_reversing_holds_by_adhesion_then_clamps() {
        // 10 m straight down, r = 0.0625: weight along the flow ρAgL = 2400·0.012272·9.80665·10
        // = 2888.4 N exceeds the adhesion 2π·0.0625·10·120 = 471.2 N; the column would pull the
        // pump side into tension, so the inlet pressure clamps at 0 and the wall carries only
        // the adhesion limit (acting up on the concrete, down on the pipe).
        let route =
            Route::bare(&[Vector3::new(0.0, 0.0, 10.0), Vector3::zeros()], &[0.0625]).unwrap();
        let s = stage_forces(&route, &input(1e6, 0.02));
        assert_eq!(s.reversing.pressures, vec![0.0, 0.0]);
        let adhesion = 2.0 * std::f64::consts::PI * 0.0625 * 10.0 * 120.0;
        let total = s.reversing.forces[0] + s.reversing.forces[1];
        assert!((total - Vector3::new(0.0, 0.0, -adhesion)).norm() < 1e-9 * adhesion);
    }
}
