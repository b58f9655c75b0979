// The four manoeuvres of Table 4 of papers/001 on the four-boom rig (models/rig4), rigid model:
// from the horizontal posture the cylinders are driven one after the other by STEP functions
// (cylinder j from 10(j − 1) s to 10 j s, as in Table 4) to the rig's ground, wall and roof
// postures of Table 3; the horizontal manoeuvre lifts cylinder 1 by 10 mm in 1 s. The stroke
// changes are those of this rig's linkages (Table 4's millimetres belong to the paper's own
// linkage geometry). Output: the tip path, joint angles and cylinder forces over time, and the
// peak force of each cylinder.
//
//   boomdyn run scripts/motion_conditions.rhai          (writes out/motion_*.csv, out/motion_conditions.md)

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

let md = "| manoeuvre | final angles (°) | tip at the end (m) | peak force, cylinder 1 … 4 (kN) |\n|---|---|---|---|\n";
for name in ["horizontal", "ground", "wall", "roof"] {
    set_posture(m, "horizontal");
    let r = run_motion(m, #{ drives: manoeuvres[name], model: "rigid", duration: 45.0, dt: 0.01, outputs: ["tip"] });
    r.to_csv(`out/motion_${name}.csv`);
    let last = r.times().len() - 1;
    let angles = [1, 2, 3, 4].map(|j| (r.angles(j)[last] * 10.0).round() / 10.0);
    let tip = r.path("tip")[last].map(|x| (x * 1000.0).round() / 1000.0);
    let forces = [1, 2, 3, 4].map(|j| (r.max_force(j) / 100.0).round() / 10.0);
    md += `| ${name} | ${angles} | ${tip} | ${forces} |` + "\n";
}
write_text("out/motion_conditions.md", md);
print(md);
