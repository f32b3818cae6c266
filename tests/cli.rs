//! The `eval` example's command line: output formats, and a clear message for every failure.
#![cfg(feature = "serde")]

#[path = "../examples/eval.rs"]
#[allow(dead_code)]
mod eval;

/// Runs `eval` with `args` and `stdin`; returns (status, stdout) or the usage error message.
fn run(args: &[&str], stdin: &str) -> Result<(u8, String), String> {
    let args: Vec<String> = args.iter().map(|s| s.to_string()).collect();
    let mut input = std::io::Cursor::new(stdin.as_bytes().to_vec());
    let mut out = Vec::new();
    let code = eval::run(&args, &mut input, &mut out)?;
    Ok((code, String::from_utf8(out).unwrap()))
}

fn err(args: &[&str]) -> String {
    run(args, "").expect_err("expected a usage error")
}

const TEAPOT: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/examples/stacks/teapot-constant.json"
);

#[test]
fn grid_csv_has_the_header_and_one_row_per_sample() {
    let (code, out) = run(
        &[TEAPOT, "--angles", "0:60:30", "--wavelengths", "400,550"],
        "",
    )
    .unwrap();
    assert_eq!(code, 0);
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines[0], "wavelength_nm,angle_deg,Rs,Rp,R,Ts,Tp,T,A");
    assert_eq!(lines.len(), 1 + 2 * 3);
    assert!(lines[1].starts_with("400,0,"));
    assert!(lines[6].starts_with("550,60,"));
    for line in &lines[1..] {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        assert_eq!(v.len(), 9);
        // R is the mean of Rs and Rp, T of Ts and Tp, and R + T + A = 1.
        assert!((v[4] - 0.5 * (v[2] + v[3])).abs() < 1e-15);
        assert!((v[7] - 0.5 * (v[5] + v[6])).abs() < 1e-15);
        assert!((v[4] + v[7] + v[8] - 1.0).abs() < 1e-12);
    }
}

#[test]
fn cases_print_one_line_per_input_in_order_and_report_errors() {
    let input = concat!(
        r#"{"stack": {"ambient": 1, "substrate": {"n": 1.5}}, "angle_deg": 0, "wavelength_nm": 500}"#,
        "\n",
        r#"{"stack": {"ambient": 1, "substrate": {"n": -1.5}}, "angle_deg": 0, "wavelength_nm": 500}"#,
        "\nnot json\n",
        r#"{"stack": {"ambient": 1, "substrate": {"n": 1.5}}, "angle_deg": 100, "wavelength_nm": 500}"#,
        "\n",
        r#"{"stack": {"ambient": 1, "substrate": {"n": 1.5}}, "wavelength_nm": 500}"#,
        "\n",
        r#"{"stack": {"ambient": 1, "substrate": {"n": 1.5}}, "angle_deg": 10, "wavelength_nm": 500, "x": 1}"#,
        "\n",
        r#"{"stack": {"ambient": 1, "substrate": {"n": 2.0}}, "angle_deg": 0, "wavelength_nm": 500}"#,
        "\n",
    );
    let (code, out) = run(&["--cases", "-"], input).unwrap();
    assert_eq!(code, 1, "a failed line makes the exit status 1");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 7);
    // Bare interface, normal incidence: R = ((1 − 1.5)/(1 + 1.5))² = 0.04.
    let first: serde_json::Value = serde_json::from_str(lines[0]).unwrap();
    assert!((first["R"].as_f64().unwrap() - 0.04).abs() < 1e-15);
    assert!(
        lines[0].starts_with(r#"{"Rs":"#),
        "fields in the documented order: {}",
        lines[0]
    );
    let keys: Vec<&str> = first
        .as_object()
        .unwrap()
        .keys()
        .map(|s| s.as_str())
        .collect();
    for k in ["Rs", "Rp", "Ts", "Tp", "R", "T", "A"] {
        assert!(keys.contains(&k));
    }
    assert!(lines[1].contains(r#""error":"line 2: "#) && lines[1].contains("n = -1.5 must be > 0"));
    assert!(lines[2].contains("line 3: malformed JSON"));
    assert!(lines[3].contains("line 4: angle_deg: 100 is outside 0..=90"));
    assert!(lines[4].contains("line 5: missing field 'angle_deg'"));
    assert!(lines[5].contains("line 6: unknown field 'x'"));
    let last: serde_json::Value = serde_json::from_str(lines[6]).unwrap();
    assert!((last["R"].as_f64().unwrap() - 1.0 / 9.0).abs() < 1e-15);
}

#[test]
fn amplitudes_are_added_on_request() {
    let input = r#"{"stack": {"ambient": 1, "substrate": {"n": 1.5}}, "angle_deg": 0, "wavelength_nm": 500}"#;
    let (code, out) = run(&["--cases", "-", "--amplitudes"], input).unwrap();
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    // r_s = (1 − 1.5)/(1 + 1.5) = −0.2, r_p = +0.2 (Born & Wolf), t = 2/(2.5) = 0.8.
    assert!((v["gamma_s_re"].as_f64().unwrap() + 0.2).abs() < 1e-15);
    assert!((v["gamma_p_re"].as_f64().unwrap() - 0.2).abs() < 1e-15);
    assert!((v["tau_s_re"].as_f64().unwrap() - 0.8).abs() < 1e-15);
    assert_eq!(v["tau_p_im"].as_f64().unwrap(), 0.0);
}

#[test]
fn help_explains_the_modes() {
    let (code, out) = run(&["--help"], "").unwrap();
    assert_eq!(code, 0);
    for word in [
        "--angles",
        "--wavelengths",
        "--cases",
        "--amplitudes",
        "--list-materials",
    ] {
        assert!(out.contains(word), "help mentions {word}");
    }
}

#[test]
fn bad_arguments_give_clear_messages() {
    assert!(err(&["--bogus"]).contains("unknown option '--bogus'"));
    assert!(err(&[]).contains("no stack file given"));
    assert!(err(&[TEAPOT, "--angles"]).contains("--angles needs a value"));
    assert!(err(&[TEAPOT, "--angles", "0:95:5"]).contains("outside 0..=90"));
    assert!(err(&[TEAPOT, "--angles", "a,b"]).contains("'a' is not a finite number"));
    assert!(err(&[TEAPOT, "--angles", "10:0:1"]).contains("STOP >= START"));
    assert!(err(&[TEAPOT, "--angles", "0:10"]).contains("START:STOP:STEP"));
    assert!(err(&[TEAPOT, "--wavelengths", "0,500"]).contains("must be > 0"));
    assert!(err(&[TEAPOT, TEAPOT]).contains("unexpected extra argument"));
}

/// The range and list parser shared with `plot` (examples/common/cli_args.rs).
#[test]
fn malformed_ranges_and_lists_give_clear_messages() {
    // (option, value, parts of the message). The "too many points" cases overflow usize (and,
    // the second, f64) in (STOP − START)/STEP: an error, not a panic or a huge allocation.
    let cases: [(&str, &str, &[&str]); 15] = [
        ("--angles", "", &["--angles", "empty value"]),
        ("--angles", "  ", &["--angles", "empty value"]),
        ("--angles", "10,,20", &["empty entry in '10,,20'"]),
        ("--angles", "10,", &["empty entry in '10,'"]),
        ("--angles", "0::5", &["empty entry in '0::5'"]),
        ("--angles", "0:10:1:2", &["START:STOP:STEP", "4 parts"]),
        ("--angles", "0:10:0", &["STEP > 0", "'0:10:0'"]),
        ("--angles", "0:10:-1", &["STEP > 0"]),
        ("--angles", "0:nan:1", &["'nan' is not a finite number"]),
        ("--angles", "0:10:inf", &["'inf' is not a finite number"]),
        ("--wavelengths", "400:x:5", &["--wavelengths", "'x'"]),
        ("--wavelengths", "-5:500:5", &["-5 nm must be > 0"]),
        ("--wavelengths", "1:1e30:1e-3", &["too many points"]),
        ("--wavelengths", "1:1.7e308:1e-308", &["too many points"]),
        ("--wavelengths", "1:10000001:1", &["too many points"]),
    ];
    for (option, value, parts) in cases {
        let e = err(&[TEAPOT, option, value]);
        for part in parts {
            assert!(e.contains(part), "{option} '{value}': '{e}' lacks '{part}'");
        }
    }
}

/// Ranges include STOP when it is on the grid up to rounding, and a list keeps its order.
#[test]
fn ranges_and_lists_expand_as_documented() {
    let angles = |spec: &str| -> Vec<String> {
        let (code, out) = run(&[TEAPOT, "--angles", spec, "--wavelengths", "500"], "").unwrap();
        assert_eq!(code, 0);
        out.lines()
            .skip(1)
            .map(|l| l.split(',').nth(1).unwrap().to_string())
            .collect()
    };
    assert_eq!(angles("0:1:0.1").len(), 11);
    assert_eq!(angles("0:1:0.1").last().unwrap(), "1");
    assert_eq!(angles("5:5:1"), ["5"]);
    assert_eq!(angles("0:10:4"), ["0", "4", "8"]);
    assert_eq!(angles(" 30, 0 ,60"), ["30", "0", "60"]);
    assert!(err(&["missing.json"]).contains("cannot read stack file 'missing.json'"));
    assert!(err(&["--cases", "missing.jsonl"]).contains("cannot read cases file"));
    assert!(err(&["--cases", "-", TEAPOT]).contains("--cases takes no stack file"));
    assert!(err(&[TEAPOT, "--amplitudes"]).contains("--amplitudes goes with --cases"));
}

#[test]
fn bad_stack_files_name_the_problem() {
    let dir = std::env::temp_dir().join(format!("multifilm-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_string_lossy().into_owned()
    };
    let bad_json = write("bad.json", "{\"ambient\": 1.0,\n \"substrate\": }");
    let msg = err(&[&bad_json]);
    assert!(msg.contains("malformed JSON at line 2"), "{msg}");
    let neg = write(
        "neg.json",
        r#"{"layers": [{"material": {"n": 1.4}, "thickness_nm": -3}], "substrate": {"n": 1.5}}"#,
    );
    assert!(err(&[&neg]).contains("layer 1: thickness_nm = -3 must be >= 0"));
    let range = write(
        "range.json",
        r#"{"layers": [{"material": {"table": [[400, 1.4, 0], [600, 1.5, 0]]}, "thickness_nm": 10}], "substrate": {"n": 1.5}}"#,
    );
    let msg = err(&[&range, "--wavelengths", "380"]);
    assert!(
        msg.contains("layer 1") && msg.contains("380 nm") && msg.contains("400-600 nm"),
        "{msg}"
    );
    let absorbing = write(
        "abs.json",
        r#"{"ambient": {"n": 1.0, "k": 0.1}, "substrate": {"n": 1.5}}"#,
    );
    assert!(err(&[&absorbing]).contains("must not absorb"));
    let metal_substrate = write("metal.json", r#"{"substrate": {"n": 1.0, "k": 6.9}}"#);
    assert!(err(&[&metal_substrate, "--from-substrate"]).contains("must not absorb"));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn list_materials_names_every_dataset_with_its_range() {
    let (code, out) = run(&["--list-materials"], "").unwrap();
    assert_eq!(code, 0);
    for name in [
        "Ag_JohnsonChristy1972",
        "Al_Rakic1995",
        "Si_Green2008",
        "SiO2_fused_Malitson1965",
        "BK7",
        "air",
    ] {
        assert!(out.lines().any(|l| l.starts_with(name)), "{name} listed");
    }
    let ag = out.lines().find(|l| l.starts_with("Ag ")).unwrap();
    assert!(ag.contains("300-1700 nm") && ag.contains("McPeak"), "{ag}");
}

#[test]
fn library_stacks_evaluate() {
    let teapot = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/stacks/teapot.json");
    let (code, out) = run(
        &[teapot, "--angles", "0", "--wavelengths", "360:830:10"],
        "",
    )
    .unwrap();
    assert_eq!(code, 0);
    assert_eq!(out.lines().count(), 1 + 48);
}

/// `--cases --path P`: every path evaluates the same smooth lines; f64 paths agree with the scalar
/// one to 1e-13, f32 paths to 3e-5, the default table to its 1e-2; several wavelengths give
/// arrays; rough lines and --amplitudes are scalar-only; an unknown path is a usage error.
#[test]
fn cases_go_through_every_path() {
    let stack: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(TEAPOT).unwrap()).unwrap();
    let stack = stack.to_string();
    let stack = stack.as_str();
    let glass = r#"{"ambient": 1.0, "layers": [{"material": {"n": 1.38, "k": 0.0}, "thickness_nm": 100}], "substrate": {"n": 1.52, "k": 0.0}}"#;
    let mut input = String::new();
    for (s, cos) in [(stack, 0.9), (stack, 0.3), (glass, 0.5), (stack, 0.05)] {
        input.push_str(&format!(
            "{{\"stack\": {s}, \"cos_theta\": {cos}, \"wavelengths_nm\": [400, 517.5, 635, 752.5]}}\n"
        ));
        input.push_str(&format!(
            "{{\"stack\": {s}, \"angle_deg\": 30, \"wavelength_nm\": 550}}\n"
        ));
    }
    let parse = |text: &str| -> Vec<serde_json::Value> {
        text.lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect()
    };
    let values = |v: &serde_json::Value, key: &str| -> Vec<f64> {
        match &v[key] {
            serde_json::Value::Array(a) => a.iter().map(|x| x.as_f64().unwrap()).collect(),
            x => vec![x.as_f64().unwrap()],
        }
    };
    let (code, scalar) = run(&["--cases", "-"], &input).unwrap();
    assert_eq!(code, 0, "{scalar}");
    let scalar = parse(&scalar);
    assert_eq!(values(&scalar[0], "R").len(), 4);
    assert_eq!(values(&scalar[1], "R").len(), 1);
    for (path, tol, keys) in [
        ("scalar", 0.0, &["Rs", "Rp", "Ts", "Tp", "R", "T", "A"][..]),
        ("hit", 1e-13, &["Rs", "Rp", "Ts", "Tp", "R", "T", "A"][..]),
        ("pairs", 1e-13, &["Rs", "Rp", "Ts", "Tp", "R", "T", "A"][..]),
        ("hit-f32", 3e-5, &["R", "T"][..]),
        ("pairs-f32", 3e-5, &["R", "T"][..]),
        ("table", 1e-2, &["R", "T"][..]),
    ] {
        let (code, text) = run(&["--cases", "-", "--path", path], &input).unwrap();
        assert_eq!(code, 0, "{path}: {text}");
        let got = parse(&text);
        assert_eq!(got.len(), scalar.len(), "{path}");
        for (g, s) in got.iter().zip(&scalar) {
            for key in keys {
                for (a, b) in values(g, key).iter().zip(values(s, key)) {
                    assert!((a - b).abs() <= tol, "{path} {key}: {a} vs {b}");
                }
            }
        }
    }
    let rough = r#"{"stack": {"ambient": 1.0, "layers": [], "substrate": {"n": 1.0, "k": 6.9}, "roughness": {"rms_height_nm": 20, "correlation_length_nm": 300}}, "light_angle_deg": 10, "view_angle_deg": 20, "azimuth_deg": 180, "wavelength_nm": 550}"#;
    let (code, text) = run(&["--cases", "-", "--path", "hit"], &format!("{rough}\n")).unwrap();
    assert_eq!(code, 1);
    assert!(text.contains("scalar path only"), "{text}");
    assert!(err(&["--cases", "-", "--path", "warp"]).contains("unknown path"));
    assert!(err(&[TEAPOT, "--path", "hit"]).contains("--path goes with --cases"));
}
