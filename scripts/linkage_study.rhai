// Stroke–angle curves and cylinder lever arms (dL/dθ) of every joint of the 56 m class truck
// (models/cpt56) over each joint's range, as CSV, a Markdown summary and a plot
// (out/linkage_study.svg), plus the side view of the boom in each named posture.
//
//   boomdyn run scripts/linkage_study.rhai          (writes out/linkage_*.csv, out/linkage_study.md)

let m = load_model("models/cpt56/cpt56.bdf");
let strokes = [];
let levers = [];
let md = "| joint | min angle (°) | max angle (°) | min stroke (m) | max stroke (m) | lever arm at min (m/rad) | lever arm at max (m/rad) |\n|---|---|---|---|---|---|---|\n";
for j in joints(m) {
    let steps = 36;
    let csv = "angle_deg,stroke_m,dl_dangle_m_per_rad\n";
    let lo = ();
    let hi = ();
    let xs = [];
    let ls = [];
    let rs = [];
    for k in 0..=steps {
        let a = j.min_deg + (j.max_deg - j.min_deg) * k / steps;
        let s = solve_linkage(m, j.name, #{ angle: a });
        csv += `${s.angle},${s.stroke},${s.dl_dangle}` + "\n";
        xs.push(s.angle);
        ls.push(s.stroke);
        rs.push(s.dl_dangle);
        if k == 0 { lo = s; }
        if k == steps { hi = s; }
    }
    write_text(`out/linkage_${j.name}.csv`, csv);
    strokes.push(#{ name: j.name, x: xs, y: ls });
    levers.push(#{ name: j.name, x: xs, y: rs });
    md += `| ${j.name} | ${lo.angle} | ${hi.angle} | ${lo.stroke} | ${hi.stroke} | ${lo.dl_dangle} | ${hi.dl_dangle} |` + "\n";
}
for name in postures(m) {
    set_posture(m, name);
    posture_svg(m, `out/linkage_${name}.svg`);
}
line_plot("out/linkage_study.svg", [
    #{ title: "Cylinder stroke against joint angle", x_label: "relative angle (deg)", y_label: "pin-to-pin length (m)", series: strokes },
    #{ title: "Cylinder lever arm dL/dθ", x_label: "relative angle (deg)", y_label: "dL/dθ (m/rad)", series: levers },
]);
write_text("out/linkage_study.md", md);
print(md);
