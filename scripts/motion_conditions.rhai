// The four manoeuvres of Table 4 of papers/001 on the four-boom rig (models/rig4), rigid and
// flexible models: from the horizontal posture the cylinders are driven one after the other by
// STEP functions (cylinder j from 10(j − 1) s to 10 j s, as in Table 4) to the rig's ground,
// wall and roof postures of Table 3; the horizontal manoeuvre lifts cylinder 1 by 10 mm in 1 s.
// The stroke changes are those of this rig's linkages (Table 4's millimetres belong to the
// paper's own linkage geometry). The flexible model starts hanging in static equilibrium, with
// 2 % damping in every mode of the mechanism.
//
// Output per manoeuvre: out/motion_<name>.csv (flexible: paths, deflections, forces, energy),
// out/motion_<name>.svg (tip height and first-cylinder force, rigid against flexible, like the
// paper's Figures 11 and 12); out/motion_conditions.md sums them up: final posture, peak
// cylinder forces of both models, the residual tip vibration after the drives stop and its
// decay, its frequency (upward crossings of its mean) against the modal solver's first in-plane
// mode in the final posture (the paper's Table 5 check).
//
//   boomdyn run scripts/motion_conditions.rhai

let m = load_model("models/rig4/rig4.bdf");
set_posture(m, "horizontal");
let start = posture(m).strokes;

fn drives_to(m, start, target) {
    set_posture(m, target);
    let end = posture(m).strokes;
    set_posture(m, "horizontal");
    let d = [];
    for j in 0..4 {
        d.push(step(10.0 * j, 0.0, 10.0 * (j + 1), end[j] - start[j]));
    }
    d
}

let manoeuvres = #{
    horizontal: [step(0.0, 0.0, 1.0, 0.010), (), (), ()],
    ground: drives_to(m, start, "ground"),
    wall: drives_to(m, start, "wall"),
    roof: drives_to(m, start, "roof"),
};
// When the last drive stops (s).
let stops = #{ horizontal: 1.0, ground: 40.0, wall: 40.0, roof: 40.0 };

// Half the peak-to-peak of a series over the samples with t in [t0, t1).
fn amplitude(times, values, t0, t1) {
    let lo = 1e300;
    let hi = -1e300;
    for k in 0..times.len() {
        if times[k] >= t0 && times[k] < t1 {
            lo = min(lo, values[k]);
            hi = max(hi, values[k]);
        }
    }
    0.5 * (hi - lo)
}

// Frequency of a vibration from the upward crossings of its mean over [t0, t1).
fn crossing_frequency(times, values, t0, t1) {
    let ks = [];
    for k in 0..times.len() {
        if times[k] >= t0 && times[k] < t1 { ks.push(k); }
    }
    let mean = 0.0;
    for k in ks { mean += values[k]; }
    mean /= ks.len();
    let crossings = [];
    for i in 1..ks.len() {
        let a = values[ks[i - 1]] - mean;
        let b = values[ks[i]] - mean;
        if a < 0.0 && b >= 0.0 {
            crossings.push(times[ks[i - 1]] + a / (a - b) * (times[ks[i]] - times[ks[i - 1]]));
        }
    }
    (crossings.len() - 1) / (crossings[crossings.len() - 1] - crossings[0])
}

// The modal solver's first mode with the tip moving in the boom plane (x–z).
fn first_in_plane(m) {
    let modes = run_modal(m, #{ count: 6 });
    let f = modes.frequencies();
    for i in 0..f.len() {
        let s = modes.shape(i + 1, "tip");
        if s[0] * s[0] + s[2] * s[2] > s[1] * s[1] { return f[i]; }
    }
    throw "no in-plane mode among the first six";
}

fn round_to(x, digits) {
    let s = 10.0 ** digits;
    (x * s).round() / s
}

let md = "| manoeuvre | final angles, rigid (°) | peak force cyl. 1, rigid / flexible (kN) | peak forces cyl. 2 … 4, flexible (kN) | residual tip vibration 0.5–3.5 s / 8–11 s after the stop (mm) | its frequency / modal solver, final posture (Hz) |\n|---|---|---|---|---|---|\n";
for name in ["horizontal", "ground", "wall", "roof"] {
    let stop = stops[name];
    let duration = stop + 11.0;
    let run = #{ drives: manoeuvres[name], duration: duration, dt: 0.01, outputs: ["tip"] };
    set_posture(m, "horizontal");
    let rigid = run_motion(m, run);
    run.model = "flexible";
    run.damping = 0.02;
    run.tolerance = 1e-5;
    let flexible = run_motion(m, run);
    flexible.to_csv(`out/motion_${name}.csv`);

    let t = flexible.times();
    let z_rigid = rigid.path("tip").map(|p| p[2]);
    let z_flexible = flexible.path("tip").map(|p| p[2]);
    let dz = flexible.deflection("tip").map(|d| d[2] * 1000.0);
    line_plot(`out/motion_${name}.svg`, [
        #{ title: `${name}: tip height`, x_label: "t (s)", y_label: "z (m)",
           series: [#{ name: "rigid", x: t, y: z_rigid }, #{ name: "flexible", x: t, y: z_flexible }] },
        #{ title: `${name}: first cylinder force`, x_label: "t (s)", y_label: "F (kN)",
           series: [#{ name: "rigid", x: t, y: rigid.forces(1).map(|f| f / 1000.0) },
                    #{ name: "flexible", x: t, y: flexible.forces(1).map(|f| f / 1000.0) }] },
    ]);

    let last = t.len() - 1;
    let angles = [1, 2, 3, 4].map(|j| round_to(rigid.angles(j)[last], 1));
    let peak_rigid = round_to(rigid.max_force(1) / 1000.0, 2);
    let peak_flexible = round_to(flexible.max_force(1) / 1000.0, 2);
    let others = [2, 3, 4].map(|j| round_to(flexible.max_force(j) / 1000.0, 2));
    let early = round_to(amplitude(t, dz, stop + 0.5, stop + 3.5), 2);
    let late = round_to(amplitude(t, dz, stop + 8.0, stop + 11.0), 2);
    let residual = round_to(crossing_frequency(t, dz, stop + 0.5, stop + 11.0), 3);
    set_posture(m, name);
    let modal = round_to(first_in_plane(m), 3);
    md += `| ${name} | ${angles} | ${peak_rigid} / ${peak_flexible} | ${others} | ${early} / ${late} | ${residual} / ${modal} |` + "\n";
}
write_text("out/motion_conditions.md", md);
print(md);
