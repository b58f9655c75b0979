// Stroke–angle curves and cylinder lever arms (dL/dθ) of every joint of the 56 m class truck
// (models/cpt56) over each joint's valid range, as CSV and a Markdown summary, plus the side
// view of the boom in each named posture.
//
//   boomdyn run scripts/linkage_study.rhai          (writes out/linkage_*.csv, out/linkage_study.md)

let m = load_model("models/cpt56/cpt56.bdf");
let md = "| joint | min angle (°) | max angle (°) | min stroke (m) | max stroke (m) | lever arm at min (m/rad) | lever arm at max (m/rad) |\n|---|---|---|---|---|---|---|\n";
for j in joints(m) {
    let steps = 36;
    let csv = "angle_deg,stroke_m,dl_dangle_m_per_rad\n";
    let lo = ();
    let hi = ();
    for k in 0..=steps {
        let a = j.min_deg + (j.max_deg - j.min_deg) * k / steps;
        let s = solve_linkage(m, j.name, #{ angle: a });
        csv += `${s.angle},${s.stroke},${s.dl_dangle}` + "\n";
        if k == 0 { lo = s; }
        if k == steps { hi = s; }
    }
    write_text(`out/linkage_${j.name}.csv`, csv);
    md += `| ${j.name} | ${lo.angle} | ${hi.angle} | ${lo.stroke} | ${hi.stroke} | ${lo.dl_dangle} | ${hi.dl_dangle} |` + "\n";
}
for name in postures(m) {
    set_posture(m, name);
    posture_svg(m, `out/linkage_${name}.svg`);
}
write_text("out/linkage_study.md", md);
print(md);
