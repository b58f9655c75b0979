// The four-boom test rig (models/rig4, papers/001): the first natural frequency in the vertical
// plane in its four postures against the test and simulation values of Table 5 of that paper.
//
//   boomdyn run scripts/rig_frequencies.rhai          (writes out/rig_frequencies.md and .csv)

let m = load_model("models/rig4/rig4.bdf");
// Table 5 of papers/001: [test, simulation] (Hz).
let table5 = #{ horizontal: [0.812, 0.872], ground: [0.829, 0.920], wall: [0.861, 0.903], roof: [1.040, 1.184] };

// The first mode whose tip moves mostly in the boom plane (X–Z at slew 0) rather than across it.
fn first_vertical(modes) {
    for i in 1..=modes.count() {
        let s = modes.shape(i, "tip");
        if (s[0] * s[0] + s[2] * s[2]).sqrt() > s[1].abs() {
            return [i, modes.frequencies()[i - 1]];
        }
    }
    throw "no mode moves the tip in the boom plane";
}

let text = "| posture | mode | first vertical (Hz) | test (Hz) | difference (%) | paper's simulation (Hz) |\n|---|---|---|---|---|---|\n";
let csv = "posture,mode,frequency_hz,test_hz,difference_pct,paper_simulation_hz\n";
for name in ["horizontal", "ground", "wall", "roof"] {
    set_posture(m, name);
    let modes = run_modal(m, #{ count: 8 });
    let v = first_vertical(modes);
    let test = table5[name][0];
    let diff = (v[1] - test) / test * 100.0;
    text += `| ${name} | ${v[0]} | ${(v[1] * 1000.0).round() / 1000.0} | ${test} | ${(diff * 10.0).round() / 10.0} | ${table5[name][1]} |` + "\n";
    csv += `${name},${v[0]},${v[1]},${test},${diff},${table5[name][1]}` + "\n";
}
write_text("out/rig_frequencies.md", text);
write_text("out/rig_frequencies.csv", csv);
print(text);
