//! The desktop app in a real X window (Xvfb, drawn by lavapipe), driven from outside as a
//! person would: real key presses, typing and clicks through the X server (xdotool), and a
//! screenshot of the screen (ImageMagick's `import`). One session, in order: the launch
//! screenshot (the room and the command box, by pixels), a typed command flown to its room,
//! keys that move the drone the way they say, a marker placed by a click and flown to, and a
//! click outside the room refused; then the same over a MAVLink autopilot, and over the
//! Monaco city (its buildings drawn, a typed command flown, pins clicked on open ground and
//! inside a building; a command flown by `aerie sitl --osm` over MAVLink); and a scenario file
//! opened with its command waiting. Built only with `--features window`; needs `Xvfb`, `xdotool` and
//! `import` (scripts/setup.sh installs them).

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{self, Receiver};
use std::time::{Duration, Instant};

/// A virtual X display, closed on drop.
struct Display {
    server: Child,
    name: String,
}

impl Display {
    /// Xvfb picks the display number itself (`-displayfd`): it skips numbers a live server
    /// holds and takes over the lock of a dead one, so sockets left behind by servers that
    /// were killed (a cancelled run, a crashed machine) never exhaust the numbers.
    fn start() -> Display {
        let mut server = Command::new("Xvfb")
            .args([
                "-displayfd",
                "1",
                "-screen",
                "0",
                "1280x720x24",
                "-nolisten",
                "tcp",
            ])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("Xvfb (Debian xvfb; scripts/setup.sh installs it)");
        let stdout = server.stdout.take().expect("Xvfb's stdout");
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            let mut line = String::new();
            let _ = BufReader::new(stdout).read_line(&mut line);
            let _ = tx.send(line);
        });
        let number = rx
            .recv_timeout(Duration::from_secs(10))
            .expect("Xvfb did not say its display number within 10 s");
        let number: u32 = number
            .trim()
            .parse()
            .unwrap_or_else(|_| panic!("Xvfb wrote {number:?} where its display number belongs"));
        Display {
            server,
            name: format!(":{number}"),
        }
    }

    fn tool(&self, program: &str, args: &[&str]) -> String {
        let out = Command::new(program)
            .args(args)
            .env("DISPLAY", &self.name)
            .output()
            .unwrap_or_else(|e| panic!("{program}: {e}"));
        assert!(
            out.status.success(),
            "{program} {args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8_lossy(&out.stdout).into_owned()
    }

    fn xdotool(&self, args: &[&str]) -> String {
        self.tool("xdotool", args)
    }
}

impl Drop for Display {
    /// SIGTERM first: Xvfb removes its socket and lock file only when it is asked to stop;
    /// SIGKILL (what `Child::kill` sends) leaves both behind.
    fn drop(&mut self) {
        let terminated = Command::new("kill")
            .args(["-TERM", &self.server.id().to_string()])
            .status()
            .is_ok_and(|s| s.success());
        if terminated {
            let until = Instant::now() + Duration::from_secs(5);
            while Instant::now() < until {
                if let Ok(Some(_)) = self.server.try_wait() {
                    return;
                }
                std::thread::sleep(Duration::from_millis(20));
            }
        }
        let _ = self.server.kill();
        let _ = self.server.wait();
    }
}

/// The app, its stdout read line by line on a thread.
struct App {
    child: Child,
    lines: Receiver<String>,
    seen: Vec<String>,
}

/// One window at a time: two apps drawing on lavapipe at once starve each other on 2 cores.
fn one_at_a_time() -> std::sync::MutexGuard<'static, ()> {
    static ONE: std::sync::Mutex<()> = std::sync::Mutex::new(());
    ONE.lock().unwrap_or_else(|p| p.into_inner())
}

impl App {
    fn start_with(display: &Display, args: &[&str]) -> App {
        let mut child = Command::new(env!("CARGO_BIN_EXE_aerie"))
            .args(["app", "--trace"])
            .args(args)
            .env("DISPLAY", &display.name)
            .env("XDG_RUNTIME_DIR", std::env::temp_dir())
            .env_remove("WAYLAND_DISPLAY")
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("the aerie binary");
        let stdout = child.stdout.take().expect("stdout");
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines().map_while(Result::ok) {
                if tx.send(line).is_err() {
                    break;
                }
            }
        });
        App {
            child,
            lines: rx,
            seen: Vec::new(),
        }
    }

    /// The first line from now on that starts with `prefix`.
    fn wait_for(&mut self, prefix: &str, timeout: Duration) -> String {
        let until = Instant::now() + timeout;
        loop {
            let left = until.saturating_duration_since(Instant::now());
            match self.lines.recv_timeout(left) {
                Ok(line) => {
                    self.seen.push(line.clone());
                    if line.starts_with(prefix) {
                        return line;
                    }
                }
                Err(_) => panic!(
                    "no line starting {prefix:?} within {timeout:?}; the last lines:\n{}",
                    self.seen[self.seen.len().saturating_sub(15)..].join("\n")
                ),
            }
        }
    }

    /// The drone's latest true state line: (time, [x, y, z], yaw, mode).
    fn state(&mut self) -> (f64, [f64; 3], f64, String) {
        let line = self.wait_for("state:", Duration::from_secs(10));
        let w: Vec<&str> = line.split_whitespace().collect();
        let f = |i: usize| w[i].parse::<f64>().unwrap_or_else(|_| panic!("{line}"));
        (f(2), [f(4), f(5), f(6)], f(8), w[w.len() - 1].to_string())
    }

    /// Waits until a state line says the drone has stopped (`mode` and speed from two lines).
    fn settle(&mut self, seconds: f64) -> (f64, [f64; 3], f64, String) {
        let start = self.state().0;
        loop {
            let s = self.state();
            if s.0 >= start + seconds {
                return s;
            }
        }
    }
}

impl Drop for App {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn screenshot(display: &Display, path: &Path) -> image::RgbaImage {
    display.tool("import", &["-window", "root", path.to_str().unwrap()]);
    image::open(path).expect("the screenshot").to_rgba8()
}

/// Pixels of a region whose colour is near `rgb`.
fn share_near(img: &image::RgbaImage, region: [u32; 4], rgb: [u8; 3], tol: i32) -> f64 {
    let [x0, y0, x1, y1] = region;
    let mut n = 0;
    let mut near = 0;
    for y in y0..y1 {
        for x in x0..x1 {
            let p = img.get_pixel(x, y);
            n += 1;
            if (0..3).all(|i| (i32::from(p[i]) - i32::from(rgb[i])).abs() <= tol) {
                near += 1;
            }
        }
    }
    f64::from(near) / f64::from(n.max(1))
}

/// The room's floor shows its three rooms' tints in the middle of the window.
fn room_tints(img: &image::RgbaImage) -> [usize; 3] {
    let mut counts = [0; 3];
    for y in 80..560 {
        for x in 360..930 {
            let p = img.get_pixel(x, y);
            let (r, g, b) = (i32::from(p[0]), i32::from(p[1]), i32::from(p[2]));
            if r > g + 25 && r > b + 25 {
                counts[0] += 1;
            } else if g > r + 25 && g > b + 15 {
                counts[1] += 1;
            } else if b > r + 25 && b > g + 15 {
                counts[2] += 1;
            }
        }
    }
    counts
}

fn cell_pixel(app: &App, cell: &str) -> (String, String) {
    let line = app
        .seen
        .iter()
        .find(|l| l.starts_with(&format!("cell {cell} at pixel")))
        .unwrap_or_else(|| panic!("the app did not say where {cell} is"));
    let inside = line.split("pixel (").nth(1).unwrap().trim_end_matches(')');
    let (x, y) = inside.split_once(", ").unwrap();
    (x.to_string(), y.to_string())
}

/// Waits until egui rings the command box (it has the keyboard), and returns that screenshot.
fn box_has_the_keyboard(display: &Display, path: &Path) -> image::RgbaImage {
    let until = Instant::now() + Duration::from_secs(30);
    loop {
        let shot = screenshot(display, path);
        if share_near(&shot, [12, 26, 325, 27], [192, 222, 255], 12) >= 0.8 {
            return shot;
        }
        assert!(
            Instant::now() < until,
            "the command box never had the keyboard"
        );
        std::thread::sleep(Duration::from_millis(500));
    }
}

/// Types `command` into the box that has the keyboard and presses Enter.
fn type_command(display: &Display, command: &str) {
    display.xdotool(&["type", "--delay", "30", command]);
    display.xdotool(&["key", "Return"]);
}

/// The next flight must be `flight` (its `flight:` line within `within`), judged a success.
fn flown_to_success(app: &mut App, flight: &str, within: Duration) {
    assert_eq!(app.wait_for("flight:", within), format!("flight: {flight}"));
    assert_eq!(
        app.wait_for("result:", Duration::from_secs(5)),
        "result: success"
    );
}

/// Types "go to the cafe de paris" over Monaco: it must be grounded to the café and flown
/// to success.
fn flies_the_cafe_de_paris(display: &Display, app: &mut App) {
    type_command(display, "go to the cafe de paris");
    let grounded = app.wait_for("grounded:", Duration::from_secs(30));
    assert!(
        grounded.to_lowercase().contains("café_de_paris"),
        "{grounded}"
    );
    flown_to_success(app, "go to the cafe de paris", Duration::from_secs(180));
}

/// Starts the app, waits until it has drawn, gives its window the X focus, and waits for the
/// first state line (the cell positions come before it); returns the app and its window id.
fn launch(display: &Display, args: &[&str]) -> (App, String) {
    let mut app = App::start_with(display, args);
    app.wait_for("ready", Duration::from_secs(120));
    let window = display
        .xdotool(&["search", "--sync", "--name", "aerie"])
        .lines()
        .next()
        .expect("the app's window")
        .to_string();
    display.xdotool(&["windowfocus", "--sync", &window]);
    app.wait_for("state:", Duration::from_secs(10));
    (app, window)
}

#[test]
fn the_desktop_app_launches_flies_a_typed_command_keys_and_a_clicked_marker() {
    let _one = one_at_a_time();
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("app-test");
    std::fs::create_dir_all(&out).unwrap();
    let display = Display::start();
    let (mut app, window) = launch(&display, &[]);

    // Launch: the room (its three tinted rooms) and the command box (egui's dark text field
    // inside the lighter left panel).
    // The first frames may still be on their way to the X server: look until they are there.
    let until = Instant::now() + Duration::from_secs(30);
    let (shot, tints) = loop {
        let shot = screenshot(&display, &out.join("launch.png"));
        let tints = room_tints(&shot);
        let ring = share_near(&shot, [12, 26, 325, 27], [192, 222, 255], 12);
        if (tints.iter().all(|&n| n > 500) && ring > 0.8) || Instant::now() > until {
            break (shot, tints);
        }
        std::thread::sleep(Duration::from_millis(500));
    };
    assert!(
        tints.iter().all(|&n| n > 500),
        "room tints {tints:?}: the room is not drawn"
    );
    let panel = share_near(&shot, [0, 200, 330, 700], [27, 27, 27], 6);
    assert!(panel > 0.5, "the left panel covers {panel} of its area");
    let field = share_near(&shot, [12, 28, 325, 43], [10, 10, 10], 6);
    assert!(field > 0.6, "the command box covers {field} of its strip");
    // egui rings the field that has the keyboard: the command box, from the start.
    let ring = share_near(&shot, [12, 26, 325, 27], [192, 222, 255], 12);
    assert!(
        ring > 0.8,
        "the command box's focus ring covers {ring} of its top edge"
    );

    // Language: the box has the keyboard from the start.
    type_command(&display, "go to the green room");
    assert_eq!(
        app.wait_for("grounded:", Duration::from_secs(20)),
        "grounded: room green"
    );
    let moving = app.wait_for("moving:", Duration::from_secs(20));
    flown_to_success(&mut app, "go to the green room", Duration::from_secs(120));
    eprintln!("{moving}");

    // Keys: Escape hands them back to the drone; T takes off, S flies back, R climbs, L lands.
    display.xdotool(&["key", "Escape"]);
    display.xdotool(&["key", "t"]);
    let (_, up, yaw, _) = app.settle(4.0);
    assert!(up[2] > 0.3, "take-off left the drone at {up:?}");
    let hold = |key: &str, seconds: &str| {
        display.xdotool(&["keydown", key]);
        std::thread::sleep(Duration::from_secs_f64(seconds.parse().unwrap()));
        display.xdotool(&["keyup", key]);
    };
    // Back (S), not forward: the green room's wall with the blue room is just ahead.
    hold("s", "1.0");
    let (_, fwd, _, mode) = app.settle(1.5);
    let along = (fwd[0] - up[0]) * yaw.cos() + (fwd[1] - up[1]) * yaw.sin();
    assert!(
        along < -0.15,
        "S moved {along} m along the heading ({up:?} -> {fwd:?})"
    );
    assert_eq!(mode, "Direct");
    hold("r", "0.8");
    let (_, higher, ..) = app.settle(1.5);
    assert!(
        higher[2] > fwd[2] + 0.1,
        "R climbed from {fwd:?} to {higher:?}"
    );
    display.xdotool(&["key", "l"]);
    let (_, landed, ..) = app.settle(5.0);
    assert!(landed[2] < 0.1, "L left the drone at {landed:?}");

    // Markers: a click outside the room is refused; a click on a free cell places a marker,
    // and M flies to it.
    let (x, y) = cell_pixel(&app, "(-1, 1, 0)");
    display.xdotool(&["mousemove", "--window", &window, &x, &y, "click", "1"]);
    let refused = app.wait_for("marker refused:", Duration::from_secs(10));
    assert!(refused.contains("outside the room"), "{refused}");
    let (x, y) = cell_pixel(&app, "(3, 0, 0)");
    display.xdotool(&["mousemove", "--window", &window, &x, &y, "click", "1"]);
    let placed = app.wait_for("marker 1:", Duration::from_secs(10));
    assert_eq!(placed, "marker 1: Goal at (3, 0, 0)");
    display.xdotool(&["key", "m"]);
    flown_to_success(&mut app, "1 marker", Duration::from_secs(120));
    let (_, end, ..) = app.settle(0.5);
    assert_eq!(
        ((end[0] / 0.5).floor(), (end[1] / 0.5).floor()),
        (3.0, 0.0),
        "{end:?}"
    );
}

/// `aerie sitl` on loopback, killed on drop.
struct Sitl(Child);

impl Drop for Sitl {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// `aerie sitl` with `args` on a free loopback port, and the address it listens on.
fn sitl(args: &[&str]) -> (Sitl, String) {
    let mut sitl = Command::new(env!("CARGO_BIN_EXE_aerie"))
        .arg("sitl")
        .args(args)
        .args(["--mavlink", "udpin:127.0.0.1:0", "--duration", "150"])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("aerie sitl");
    let mut first = String::new();
    BufReader::new(sitl.stdout.take().unwrap())
        .read_line(&mut first)
        .unwrap();
    assert!(first.contains("on udp 127.0.0.1:"), "{first}");
    let at = first.trim().rsplit(' ').next().unwrap().to_string();
    (Sitl(sitl), at)
}

#[test]
fn the_desktop_app_flies_a_typed_command_on_a_mavlink_autopilot_judged_by_its_telemetry() {
    let _one = one_at_a_time();
    let (_sitl, at) = sitl(&["--world", "indoor"]);
    let display = Display::start();
    let vehicle = format!("mavlink:udpout:{at}");
    let (mut app, _window) = launch(&display, &["--vehicle", &vehicle]);
    // The command box must have the keyboard before typing (see the first test).
    let shot = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("app-mavlink.png");
    box_has_the_keyboard(&display, &shot);
    type_command(&display, "go to the blue room");
    assert_eq!(
        app.wait_for("grounded:", Duration::from_secs(20)),
        "grounded: room blue"
    );
    flown_to_success(&mut app, "go to the blue room", Duration::from_secs(120));
}

/// The ground point of the trace's grid nearest `want` metres from the start whose status
/// starts with `status`: its pixel.
fn ground_pixel(app: &App, status: &str, want_m: f64) -> (String, String, String) {
    let mut best: Option<(f64, &String)> = None;
    for line in app.seen.iter().filter(|l| l.starts_with("ground (")) {
        let (at, rest) = line["ground (".len()..].split_once(')').unwrap();
        let (e, n) = at.split_once(", ").unwrap();
        let (e, n): (f64, f64) = (e.parse().unwrap(), n.parse().unwrap());
        let what = rest.split_once("): ").unwrap().1;
        if !what.starts_with(status) {
            continue;
        }
        let d = ((e * e + n * n).sqrt() - want_m).abs();
        if best.is_none_or(|(b, _)| d < b) {
            best = Some((d, line));
        }
    }
    let line = best
        .unwrap_or_else(|| panic!("no ground point is {status:?}"))
        .1;
    let pixel = line
        .split("pixel (")
        .nth(1)
        .unwrap()
        .split(')')
        .next()
        .unwrap();
    let (x, y) = pixel.split_once(", ").unwrap();
    (x.to_string(), y.to_string(), line.clone())
}

#[test]
fn the_desktop_app_flies_over_a_city_a_typed_command_and_clicked_pins() {
    let _one = one_at_a_time();
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("app-city");
    std::fs::create_dir_all(&out).unwrap();
    let display = Display::start();
    let osm = concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/maps/monaco.osm.pbf");
    // The casino square of Monte Carlo; four times real time, so the flights are short.
    let args = [
        "--osm",
        osm,
        "--from",
        "43.7393,7.4279",
        "--half-size",
        "250",
    ];
    let (mut app, window) = launch(&display, &[&args[..], &["--speed", "4"]].concat());

    // Launch: the city fills the view (no clear colour left, buildings of many shades) and
    // the command box has the keyboard.
    let shot = box_has_the_keyboard(&display, &out.join("launch.png"));
    let view = [345, 5, 940, 565];
    let clear = share_near(&shot, view, [41, 43, 51], 3);
    assert!(clear < 0.02, "the clear colour covers {clear} of the view");
    let mut shades = std::collections::BTreeSet::new();
    for y in (view[1]..view[3]).step_by(4) {
        for x in (view[0]..view[2]).step_by(4) {
            let p = shot.get_pixel(x, y);
            shades.insert([p[0] / 16, p[1] / 16, p[2] / 16]);
        }
    }
    assert!(
        shades.len() > 40,
        "{} shades: the city is not drawn",
        shades.len()
    );

    // Language: a landmark by name, grounded over the region and flown.
    flies_the_cafe_de_paris(&display, &mut app);

    // Pins: one inside a building is refused; one on open ground is placed and M flies it.
    display.xdotool(&["key", "Escape"]);
    let (x, y, line) = ground_pixel(&app, "refused", 60.0);
    display.xdotool(&["mousemove", "--window", &window, &x, &y, "click", "1"]);
    let refused = app.wait_for("pin refused:", Duration::from_secs(10));
    assert!(refused.contains("footprint"), "{refused} ({line})");
    let (x, y, line) = ground_pixel(&app, "open", 60.0);
    display.xdotool(&["mousemove", "--window", &window, &x, &y, "click", "1"]);
    let placed = app.wait_for("pin 1:", Duration::from_secs(10));
    eprintln!("{placed} ({line})");
    display.xdotool(&["key", "m"]);
    flown_to_success(&mut app, "1 pin", Duration::from_secs(180));
}

#[test]
fn the_desktop_app_opens_at_a_scenario_file_with_its_command_waiting() {
    let _one = one_at_a_time();
    let scenario = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../scenarios/indoor/room-red-from-blue.ron"
    );
    let display = Display::start();
    let (mut app, _window) = launch(&display, &["--scenario", scenario]);
    // The scenario's start cell, (3, 3, 0) in the blue room, not the world's.
    let (_, at, ..) = app.state();
    assert_eq!(
        ((at[0] / 0.5).floor(), (at[1] / 0.5).floor()),
        (3.0, 3.0),
        "{at:?}"
    );
    // Its command waits in the box, which has the keyboard: Enter flies it.
    let shot = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("app-scenario.png");
    box_has_the_keyboard(&display, &shot);
    display.xdotool(&["key", "Return"]);
    assert_eq!(
        app.wait_for("grounded:", Duration::from_secs(20)),
        "grounded: room red"
    );
    flown_to_success(&mut app, "go to the red room", Duration::from_secs(120));
}

#[test]
fn the_desktop_app_flies_a_city_command_on_a_mavlink_autopilot_judged_by_its_telemetry() {
    let _one = one_at_a_time();
    let osm = concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/maps/monaco.osm.pbf");
    let city = [
        "--osm",
        osm,
        "--from",
        "43.7393,7.4279",
        "--half-size",
        "250",
    ];
    let (_sitl, at) = sitl(&[&city[..], &["--speed", "2"]].concat());
    let display = Display::start();
    let vehicle = format!("mavlink:udpout:{at}");
    let (mut app, _window) = launch(&display, &[&city[..], &["--vehicle", &vehicle]].concat());
    let shot = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("app-city-mavlink.png");
    box_has_the_keyboard(&display, &shot);
    flies_the_cafe_de_paris(&display, &mut app);
}
