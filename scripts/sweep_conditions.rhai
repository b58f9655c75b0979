// Postures × pumping conditions on the 56 m class truck (models/cpt56): the tip vibration
// amplitude at 3 postures × 7 pumping frequencies × 2 pressures, laid out like Tables 3–5 of
// papers/000 (one table per direction: rows posture and pressure, columns frequency), as CSV
// and Markdown, and a picture like its Figure 13. Modes are solved once per posture.
//
//   boomdyn run scripts/sweep_conditions.rhai                 (writes out/)
//   boomdyn run scripts/sweep_conditions.rhai --shard 2/3     (a share of it; then boomdyn merge out)

let m = load_model("models/cpt56/cpt56.bdf");
let postures = ["horizontal", "small_arched", "big_arched"];
let pressures = [7.0, 10.0];
let frequencies = [0.117, 0.200, 0.233, 0.267, 0.300, 0.350, 0.383];

let t = sweep(m, #{
    postures: postures,
    pressures_mpa: pressures,
    frequencies_hz: frequencies,
    outputs: ["tip"],
    modes: 20,
    damping: 0.02,
    name: "sweep_conditions",
    out_dir: "out",
});
print(t);

// Tables 3–5 layout: per direction, one row per posture and pressure, one column per frequency
// (amplitudes in m, as the paper gives them).
fn cell(rows, posture, pressure, frequency, key) {
    for r in rows {
        if r.posture == posture && r.pressure_mpa == pressure && r.frequency_hz == frequency {
            return r[key];
        }
    }
    ()
}

let rows = t.rows();
let text = "";
let csv = "direction,posture,pressure_mpa";
for f in frequencies { csv += `,${f}`; }
csv += "\n";
for d in ["x", "y", "z"] {
    text += "\nTip vibration amplitude, " + d.to_upper() + " direction (m)\n\n| posture | pressure (MPa) |";
    let rule = "|---|---|";
    for f in frequencies { text += ` ${f} Hz |`; rule += "---|"; }
    text += "\n" + rule + "\n";
    for p in postures {
        for pr in pressures {
            text += `| ${p} | ${pr} |`;
            csv += `${d},${p},${pr}`;
            for f in frequencies {
                let a = cell(rows, p, pr, f, d);
                text += ` ${(a * 1000.0).round() / 1000.0} |`;
                csv += `,${a}`;
            }
            text += "\n";
            csv += "\n";
        }
    }
}
write_text("out/sweep_conditions_tables.md", text);
write_text("out/sweep_conditions_tables.csv", csv);
print(text);

// A picture like Figure 13: amplitude against pumping frequency per posture and pressure.
let panels = [];
for d in ["x", "y", "z"] {
    let series = [];
    for p in postures {
        for pr in pressures {
            series.push(#{ name: `${p}, ${pr} MPa`, x: frequencies, y: frequencies.map(|f| cell(rows, p, pr, f, d)) });
        }
    }
    panels.push(#{ title: "Tip vibration amplitude, " + d.to_upper() + " direction", x_label: "pumping frequency (Hz)", y_label: "amplitude (m)", series: series });
}
line_plot("out/sweep_conditions.svg", panels);
