use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn agent(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_aerie-agent"))
        .args(args)
        .output()
        .expect("runs aerie-agent")
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn corpus(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../assets/corpora/drone")
        .join(file)
}

#[test]
fn ground_prints_unit_argument_reward_and_plan() {
    let o = agent(&[
        "ground",
        "--reader",
        "single",
        "take a photo of the blue box, then go to the green room",
    ]);
    let out = stdout(&o);
    assert!(o.status.success(), "{out}\n{}", stderr(&o));
    assert!(
        out.contains("callable unit: photo_in_drone_agent_in_room"),
        "{out}"
    );
    assert!(out.contains("argument: blue_green"), "{out}");
    assert!(out.contains("reward function: reward 1000 when the drone holds a photo of the blue box and is in the green room"), "{out}");
    assert!(out.contains("take_photo"), "{out}");
    // The demo room's green room is x 0..1, y 2..3: the last cell must be there.
    let cells = out
        .lines()
        .find(|l| l.trim_start().starts_with("cells:"))
        .expect("cells line");
    let last = cells.rsplit("-> ").next().unwrap().trim();
    let xyz: Vec<i32> = last
        .trim_matches(|c| c == '(' || c == ')')
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(
        xyz[0] <= 1 && xyz[1] >= 2,
        "ends outside the green room: {last}"
    );
    assert!(out.contains("metres:"), "{out}");
}

#[test]
fn action_command_into_a_wall_stops_and_says_so() {
    // From (0,0,0), forward twice reaches the wall between the red room and the green room.
    let o = agent(&["ground", "move forward 3 squares"]);
    let out = stdout(&o);
    assert!(o.status.success(), "{out}\n{}", stderr(&o));
    assert!(out.contains("callable unit: forward"), "{out}");
    assert!(out.contains("argument: 3"), "{out}");
    assert!(
        out.contains("stopped early: a wall stands between (0, 1, 0) and (0, 2, 0)"),
        "{out}"
    );
}

#[test]
fn eval_prints_per_unit_accuracy_and_ends_with_the_accuracy_line() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("few.csv");
    std::fs::write(&file, "up 2,fly up 2 spaces\nagent_in_room red,go to the red room\ntake_photo 0,take a picture\nforward 1,\"move backward one cell , please\"\n").unwrap();
    let o = agent(&["eval", "drone", "--data", file.to_str().unwrap()]);
    let out = stdout(&o);
    assert!(o.status.success(), "{out}\n{}", stderr(&o));
    assert_eq!(
        out.lines().last().unwrap(),
        "accuracy: 0.7500 (n=4)",
        "{out}"
    );
    assert!(out.contains("agent_in_room"), "{out}");
    assert!(
        out.contains("forward") && out.contains("0.0000 (0/1)"),
        "{out}"
    );
}

#[test]
fn held_out_pairs_are_written_beside_the_model_and_score_again() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("small.csv");
    let rows: Vec<String> = std::fs::read_to_string(corpus("vanilla_pruned_actions_train.csv"))
        .unwrap()
        .lines()
        .take(300)
        .map(str::to_string)
        .collect();
    std::fs::write(&data, rows.join("\n")).unwrap();
    let out_dir = dir.path().join("held");
    let o = agent(&[
        "train",
        "drone",
        "--data",
        data.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
        "--epochs",
        "1",
        "--members",
        "1",
        "--holdout-pairs",
        "forward 1,up 2",
    ]);
    let out = stdout(&o);
    assert!(o.status.success(), "{out}\n{}", stderr(&o));
    let held = std::fs::read_to_string(out_dir.join("held_out_pairs.csv")).unwrap();
    let labels: std::collections::BTreeSet<&str> =
        held.lines().map(|l| l.split(',').next().unwrap()).collect();
    assert_eq!(
        labels.into_iter().collect::<Vec<_>>(),
        ["forward 1", "up 2"]
    );
    assert!(
        out.contains(&format!("held-out pairs: {} rows", held.lines().count())),
        "{out}"
    );
    let card = std::fs::read_to_string(out_dir.join("model.json")).unwrap();
    assert!(card.contains("\"unit_hidden_words\""), "{card}");
    let o = agent(&[
        "eval",
        "drone",
        "--data",
        out_dir.join("held_out_pairs.csv").to_str().unwrap(),
        "--model",
        out_dir.to_str().unwrap(),
        "--as-steps",
    ]);
    let last = stdout(&o).lines().last().unwrap_or("").to_string();
    assert!(last.starts_with("accuracy: "), "{}", stdout(&o));
}

#[test]
fn training_is_reproducible_from_a_seed_and_its_model_evaluates() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("small.csv");
    let rows: Vec<String> = std::fs::read_to_string(corpus("vanilla_pruned_actions_train.csv"))
        .unwrap()
        .lines()
        .take(300)
        .map(str::to_string)
        .collect();
    std::fs::write(&data, rows.join("\n")).unwrap();
    let mut weights = Vec::new();
    for run in ["a", "b"] {
        let out_dir = dir.path().join(run);
        let o = agent(&[
            "train",
            "drone",
            "--data",
            data.to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
            "--seed",
            "3",
            "--epochs",
            "2",
        ]);
        let out = stdout(&o);
        assert!(o.status.success(), "{out}\n{}", stderr(&o));
        assert!(out.contains("member 0 epoch  2: loss"), "{out}");
        assert!(out.contains("validation small="), "{out}");
        weights.push(std::fs::read(out_dir.join("model.safetensors")).unwrap());
    }
    assert_eq!(
        weights[0], weights[1],
        "same seed, same data: the weights must be bit-identical"
    );
    let o = agent(&[
        "eval",
        "drone",
        "--data",
        data.to_str().unwrap(),
        "--model",
        dir.path().join("a").to_str().unwrap(),
    ]);
    assert!(
        stdout(&o).lines().last().unwrap().starts_with("accuracy: "),
        "{}",
        stdout(&o)
    );
}

#[test]
fn train_refuses_to_write_its_model_over_a_corpus_file() {
    let dir = tempfile::tempdir().unwrap();
    // A corpus that happens to be called model.json, in the folder the model is written to.
    let data = dir.path().join("model.json");
    std::fs::write(&data, "up 2,fly up 2 spaces\n").unwrap();
    let before = std::fs::read(&data).unwrap();
    let o = agent(&[
        "train",
        "drone",
        "--data",
        data.to_str().unwrap(),
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert!(!o.status.success(), "{}", stdout(&o));
    assert!(stderr(&o).contains("it is the input"), "{}", stderr(&o));
    assert!(
        !stdout(&o).contains("epoch"),
        "refused before training: {}",
        stdout(&o)
    );
    assert_eq!(std::fs::read(&data).unwrap(), before);
}

/// The binary copied out of the build tree, where nothing shows it the way to the assets.
fn installed_copy(dir: &Path) -> PathBuf {
    let bin = dir.join("bin");
    std::fs::create_dir(&bin).unwrap();
    let exe = bin.join("aerie-agent");
    std::fs::copy(env!("CARGO_BIN_EXE_aerie-agent"), &exe).unwrap();
    exe
}

/// A tiny assets folder: three corpus files of a few rows each.
fn tiny_assets(dir: &Path) -> PathBuf {
    let corpora = dir.join("assets/corpora/drone");
    std::fs::create_dir_all(&corpora).unwrap();
    for f in [
        "vanilla_pruned_goals_train.csv",
        "vanilla_pruned_actions_train.csv",
        "unseen_pruned_unseen_actions_train.csv",
    ] {
        let rows: Vec<String> = std::fs::read_to_string(corpus(f))
            .unwrap()
            .lines()
            .take(40)
            .map(str::to_string)
            .collect();
        std::fs::write(corpora.join(f), rows.join("\n")).unwrap();
    }
    dir.join("assets")
}

#[test]
fn an_installed_binary_finds_its_assets_through_aerie_assets_or_says_to_set_it() {
    let dir = tempfile::tempdir().unwrap();
    let exe = installed_copy(dir.path());
    let model = dir.path().join("model");
    let train = |assets: Option<&Path>| {
        let mut c = Command::new(&exe);
        c.args([
            "train",
            "drone",
            "--epochs",
            "1",
            "--members",
            "1",
            "--hidden",
            "8",
        ])
        .arg("--out")
        .arg(&model)
        // Run from the copy's folder: from inside the repository the working folder's
        // assets would be found.
        .current_dir(dir.path())
        .env_remove("AERIE_ASSETS");
        if let Some(a) = assets {
            c.env("AERIE_ASSETS", a);
        }
        c.output().unwrap()
    };
    let o = train(None);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("cannot find aerie's assets folder")
            && stderr(&o).contains("set AERIE_ASSETS"),
        "{}",
        stderr(&o)
    );
    let o = train(Some(&dir.path().join("nowhere")));
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("AERIE_ASSETS is") && stderr(&o).contains("nowhere"),
        "{}",
        stderr(&o)
    );
    let assets = tiny_assets(dir.path());
    let o = train(Some(&assets));
    assert!(o.status.success(), "{}\n{}", stdout(&o), stderr(&o));
    // The counts are the tiny corpus's, so the rows came from AERIE_ASSETS.
    let rows: usize = stdout(&o)
        .lines()
        .filter(|l| l.contains(" train, "))
        .map(|l| {
            let nums: Vec<usize> = l
                .split(|c: char| !c.is_ascii_digit())
                .filter_map(|n| n.parse().ok())
                .collect();
            nums.iter().rev().take(3).sum::<usize>()
        })
        .sum();
    assert_eq!(rows, 120, "{}", stdout(&o));
    assert!(model.join("model.safetensors").exists());
}
