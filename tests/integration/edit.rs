//! `warpmorph edit`: the HTTP API and its guards, from outside, as a browser would talk to it.

use crate::cli::{run, s, tmp};
use crate::common::sample;
use std::io::{Read, Write};
use std::net::TcpStream;
use std::path::Path;
use std::time::Duration;
use warpmorph_edit::{EditServer, Session};
use warpmorph_io::ReadRecord;

/// A response: status, headers (lower-case names), body.
struct Reply {
    status: u16,
    headers: Vec<(String, String)>,
    body: Vec<u8>,
}

impl Reply {
    fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }
    fn json(&self) -> serde_json::Value {
        serde_json::from_slice(&self.body).unwrap()
    }
}

/// One HTTP/1.1 request (connection closed after it).
fn http(port: u16, method: &str, path: &str, headers: &[(&str, &str)], body: &[u8]) -> Reply {
    let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
    let mut req = format!("{method} {path} HTTP/1.1\r\nConnection: close\r\n");
    if !headers.iter().any(|(k, _)| k.eq_ignore_ascii_case("host")) {
        req.push_str(&format!("Host: 127.0.0.1:{port}\r\n"));
    }
    for (k, v) in headers {
        req.push_str(&format!("{k}: {v}\r\n"));
    }
    req.push_str(&format!("Content-Length: {}\r\n\r\n", body.len()));
    s.write_all(req.as_bytes()).unwrap();
    s.write_all(body).unwrap();
    let mut raw = Vec::new();
    s.read_to_end(&mut raw).unwrap();
    let split = raw.windows(4).position(|w| w == b"\r\n\r\n").unwrap();
    let head = String::from_utf8_lossy(&raw[..split]).to_string();
    let mut lines = head.lines();
    let status = lines
        .next()
        .unwrap()
        .split_whitespace()
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    let headers = lines
        .filter_map(|l| l.split_once(':'))
        .map(|(k, v)| (k.trim().to_ascii_lowercase(), v.trim().to_string()))
        .collect();
    let mut body = raw[split + 4..].to_vec();
    // tiny_http sends fixed-length bodies here, or chunked ones for large data.
    if head
        .to_ascii_lowercase()
        .contains("transfer-encoding: chunked")
    {
        body = dechunk(&body);
    }
    Reply {
        status,
        headers,
        body,
    }
}

fn dechunk(mut b: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    loop {
        let end = b.windows(2).position(|w| w == b"\r\n").unwrap();
        let n = usize::from_str_radix(std::str::from_utf8(&b[..end]).unwrap().trim(), 16).unwrap();
        if n == 0 {
            return out;
        }
        out.extend_from_slice(&b[end + 2..end + 2 + n]);
        b = &b[end + 4 + n..];
    }
}

/// A server on copies of the sample point files in `dir`, its port and the cookie it gives.
fn serve(dir: &Path) -> (u16, String) {
    serve_files(
        dir,
        warpmorph_edit::Files::Points,
        ["astronaut.txt", "cat.txt"],
    )
}

fn post(port: u16, cookie: &str, path: &str, body: &serde_json::Value) -> Reply {
    let origin = format!("http://127.0.0.1:{port}");
    http(
        port,
        "POST",
        path,
        &[
            ("Cookie", cookie),
            ("Origin", &origin),
            ("Content-Type", "application/json"),
        ],
        body.to_string().as_bytes(),
    )
}

#[test]
fn the_api_adds_moves_deletes_previews_and_saves() {
    let d = tmp();
    let (port, cookie) = serve(d.path());
    let state = http(port, "GET", "/api/state", &[("Cookie", &cookie)], b"").json();
    assert_eq!(
        (state["width"].as_u64(), state["height"].as_u64()),
        (Some(512), Some(512))
    );
    let mut pairs = state["pairs"].as_array().unwrap().clone();
    assert_eq!(pairs.len(), 43);
    // The mesh of the samples: the pairs and the 8 border points, no fold-over.
    let mesh = post(
        port,
        &cookie,
        "/api/mesh",
        &serde_json::json!({"pairs": pairs}),
    )
    .json();
    assert_eq!(mesh["a"].as_array().unwrap().len(), 51);
    assert!(mesh["triangles"].as_array().unwrap().len() > 80);
    assert_eq!(mesh["folds"].as_array().unwrap().len(), 0);
    // The preview is what `morph --at` writes, byte for byte.
    let preview = post(
        port,
        &cookie,
        "/api/preview",
        &serde_json::json!({"t": 0.3, "pairs": pairs}),
    );
    assert_eq!(preview.status, 200);
    assert_eq!(preview.header("content-type"), Some("image/png"));
    let at = d.path().join("at.png");
    let out = run(&[
        "morph",
        s(&sample("astronaut.png")),
        s(&sample("cat.png")),
        "--points-a",
        s(&d.path().join("astronaut.txt")),
        "--points-b",
        s(&d.path().join("cat.txt")),
        "--at",
        "0.3",
        "-o",
        s(&at),
    ]);
    assert!(out.status.success());
    assert!(
        preview.body == std::fs::read(&at).unwrap(),
        "preview differs from morph --at"
    );
    // Saving without an edit leaves both files byte for byte.
    let before = std::fs::read(d.path().join("astronaut.txt")).unwrap();
    assert_eq!(
        post(
            port,
            &cookie,
            "/api/save",
            &serde_json::json!({"pairs": pairs})
        )
        .status,
        200
    );
    assert_eq!(
        std::fs::read(d.path().join("astronaut.txt")).unwrap(),
        before
    );
    assert_eq!(
        std::fs::read(d.path().join("cat.txt")).unwrap(),
        std::fs::read(sample("cat.txt")).unwrap()
    );
    // Move pair 1 on A, delete pair 3, add one; save.
    pairs[0]["a"] = serde_json::json!([190.5, 99]);
    pairs.remove(2);
    pairs.push(serde_json::json!({"from": null, "a": [300, 300], "b": [310, 305.25]}));
    let saved = post(
        port,
        &cookie,
        "/api/save",
        &serde_json::json!({"pairs": pairs}),
    );
    assert_eq!(
        saved.status,
        200,
        "{}",
        String::from_utf8_lossy(&saved.body)
    );
    let a =
        warpmorph_core::records::points::PointFile::read(&d.path().join("astronaut.txt")).unwrap();
    let b = warpmorph_core::records::points::PointFile::read(&d.path().join("cat.txt")).unwrap();
    assert_eq!((a.points.len(), b.points.len()), (43, 43));
    assert_eq!((a.points[0].x, a.points[0].y), (190.5, 99.0));
    assert_eq!((a.points[42].x, a.points[42].y), (300.0, 300.0));
    assert_eq!((b.points[42].x, b.points[42].y), (310.0, 305.25));
    let orig = warpmorph_core::records::points::PointFile::read(&sample("astronaut.txt")).unwrap();
    assert_eq!(a.points[2], orig.points[3], "pair 3 is gone");
    // The moved line keeps its comment.
    let text = std::fs::read_to_string(d.path().join("astronaut.txt")).unwrap();
    let orig_text = std::fs::read_to_string(sample("astronaut.txt")).unwrap();
    let comment = |t: &str, n: usize| {
        t.lines()
            .filter(|l| !l.split('#').next().unwrap().trim().is_empty())
            .nth(n)
            .and_then(|l| l.split_once('#').map(|(_, c)| c.trim().to_string()))
    };
    assert_eq!(comment(&text, 0), comment(&orig_text, 0));
    // After a save the pairs are numbered in file order.
    let j = saved.json();
    assert_eq!(j["pairs"][42]["from"].as_u64(), Some(42));
    // A bad set (two pairs at one place) is an error, not a crash.
    let mut bad = j["pairs"].as_array().unwrap().clone();
    bad[1]["a"] = bad[0]["a"].clone();
    let m = post(
        port,
        &cookie,
        "/api/mesh",
        &serde_json::json!({"pairs": bad}),
    )
    .json();
    assert!(
        m["error"]
            .as_str()
            .is_some_and(|e| e.contains("astronaut.txt")),
        "{m}"
    );
    assert_eq!(
        post(
            port,
            &cookie,
            "/api/save",
            &serde_json::json!({"pairs": bad})
        )
        .status,
        422
    );
}

#[test]
fn tokens_hosts_origins_paths_and_sizes_are_guarded() {
    let d = tmp();
    let (port, cookie) = serve(d.path());
    let get = |path: &str, headers: &[(&str, &str)]| http(port, "GET", path, headers, b"").status;
    assert_eq!(get("/api/state", &[]), 403, "no cookie");
    assert_eq!(
        get("/api/state", &[("Cookie", "warpmorph_token=0123")]),
        403,
        "wrong token"
    );
    assert_eq!(get("/?token=0123", &[]), 403, "wrong token in the URL");
    assert_eq!(get("/api/state", &[("Cookie", &cookie)]), 200);
    assert_eq!(
        get(
            "/api/state",
            &[("Cookie", &cookie), ("Host", "evil.example:80")]
        ),
        403,
        "foreign Host (DNS rebinding)"
    );
    let local = format!("localhost:{port}");
    assert_eq!(
        get("/api/state", &[("Cookie", &cookie), ("Host", &local)]),
        200
    );
    assert_eq!(get("/../../etc/passwd", &[("Cookie", &cookie)]), 400);
    assert_eq!(get("/%2e%2e/Cargo.toml", &[("Cookie", &cookie)]), 400);
    assert_eq!(get("/samples/cat.png", &[("Cookie", &cookie)]), 404);
    assert_eq!(get("/", &[("Cookie", &cookie)]), 200);
    assert_eq!(get("/app.js", &[("Cookie", &cookie)]), 200);
    assert_eq!(get("/image/a", &[("Cookie", &cookie)]), 200);
    let body = serde_json::json!({"pairs": []}).to_string();
    let no_origin = http(
        port,
        "POST",
        "/api/mesh",
        &[("Cookie", &cookie)],
        body.as_bytes(),
    );
    assert_eq!(no_origin.status, 403, "a POST without Origin");
    let foreign = http(
        port,
        "POST",
        "/api/save",
        &[("Cookie", &cookie), ("Origin", "http://evil.example")],
        body.as_bytes(),
    );
    assert_eq!(foreign.status, 403, "a POST from another origin");
    let big = vec![b' '; warpmorph_edit::MAX_BODY + 10];
    let origin = format!("http://127.0.0.1:{port}");
    let r = http(
        port,
        "POST",
        "/api/mesh",
        &[("Cookie", &cookie), ("Origin", &origin)],
        &big,
    );
    assert_eq!(r.status, 413);
    // Nothing was saved by the refused requests.
    assert_eq!(
        std::fs::read(d.path().join("astronaut.txt")).unwrap(),
        std::fs::read(sample("astronaut.txt")).unwrap()
    );
}

#[test]
fn bad_point_files_stop_edit_before_it_serves_and_new_starts_empty() {
    let d = tmp();
    let bad = d.path().join("bad.txt");
    std::fs::write(&bad, "1 2\n3 x\n").unwrap();
    let edit = |pa: &Path, pb: &Path, extra: &[&str]| {
        let mut args = vec![
            "edit".to_string(),
            s(&sample("astronaut.png")).into(),
            s(&sample("cat.png")).into(),
            "--points-a".into(),
            s(pa).into(),
            "--points-b".into(),
            s(pb).into(),
        ];
        args.extend(extra.iter().map(|x| x.to_string()));
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        run(&a)
    };
    let out = edit(&bad, &sample("cat.txt"), &[]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("bad.txt:2"), "{err}");
    assert!(out.stdout.is_empty(), "a server was started");
    let (missing, missing_b) = (d.path().join("missing.txt"), d.path().join("missing-b.txt"));
    let out = edit(&missing, &missing_b, &[]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("missing.txt"));
    // With --new it starts with no points, and stops when idle.
    let out = edit(&missing, &missing_b, &["--new", "--idle", "1s"]);
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("http://127.0.0.1:"));
    assert!(!missing.exists(), "nothing is written without a save");
}

/// Whether headless Chromium, chromedriver and selenium are here (required when
/// `WARPMORPH_REQUIRE_TOOLS` is set, as in CI).
fn have_browser() -> bool {
    let ok = ["chromium", "chromedriver"].iter().all(|t| {
        std::process::Command::new(t)
            .arg("--version")
            .output()
            .is_ok_and(|o| o.status.success())
    }) && std::process::Command::new("python3")
        .args(["-c", "import selenium"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok && std::env::var_os("WARPMORPH_REQUIRE_TOOLS").is_some() {
        panic!("the browser test needs chromium, chromium-driver (Debian) and selenium (pip)");
    }
    if !ok {
        eprintln!("chromium, chromedriver or selenium is missing: the browser test is not run");
    }
    ok
}

#[test]
fn a_real_browser_adds_a_pair_drags_a_point_previews_and_saves() {
    if !have_browser() {
        return;
    }
    let d = tmp();
    let script = crate::common::root().join("tests/browser/edit.py");
    let out = std::process::Command::new("python3")
        .arg(&script)
        .arg(env!("CARGO_BIN_EXE_warpmorph"))
        .arg(d.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let shot = image::open(d.path().join("editor.png")).unwrap().to_rgb8();
    assert!(
        shot.width() >= 1500,
        "screenshot {}x{}",
        shot.width(),
        shot.height()
    );
    // README's picture of the editor is this screenshot, remade only on purpose: a blessing
    // run leaves a candidate in tests/golden/new/ to be moved to tests/data/ by hand.
    if crate::golden::blessing() {
        let new = crate::common::root().join("tests/golden/new");
        std::fs::create_dir_all(&new).unwrap();
        std::fs::copy(d.path().join("editor.png"), new.join("editor.png")).unwrap();
        panic!("editor screenshot: candidate written to tests/golden/new/editor.png; look at it, then move it to tests/data/editor.png by hand");
    }
}

/// A server on copies of two sample files (grids or lines) in `dir`.
fn serve_files(dir: &Path, what: warpmorph_edit::Files, files: [&str; 2]) -> (u16, String) {
    for f in files {
        std::fs::copy(sample(f), dir.join(f)).unwrap();
    }
    let session = Session::open(
        [&sample("astronaut.png"), &sample("cat.png")],
        [&dir.join(files[0]), &dir.join(files[1])],
        what,
        false,
        1 << 28,
    )
    .unwrap();
    let server = EditServer::start(session, 0, Duration::from_secs(120)).unwrap();
    let (port, url) = (server.port(), server.url());
    std::thread::spawn(move || server.run());
    let r = http(port, "GET", &url[url.find("/?").unwrap()..], &[], b"");
    let cookie = r
        .header("set-cookie")
        .unwrap()
        .split(';')
        .next()
        .unwrap()
        .to_string();
    (port, cookie)
}

/// `morph --at 0.4` of the samples with `flags`, as PNG bytes.
fn morph_at(dir: &Path, flags: &[&str]) -> Vec<u8> {
    let out_file = dir.join("at.png");
    let (a, b) = (sample("astronaut.png"), sample("cat.png"));
    let mut args = vec!["morph", s(&a), s(&b), "--at", "0.4", "-o", s(&out_file)];
    args.extend(flags);
    let out = run(&args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::read(&out_file).unwrap()
}

#[test]
fn grids_move_nodes_only_and_lines_come_and_go_in_pairs_of_ends() {
    use warpmorph_edit::Files;
    // Grids: the preview is morph --grid-a/--grid-b; a moved node rewrites its line only.
    let d = tmp();
    let (port, cookie) = serve_files(
        d.path(),
        Files::Grids,
        ["astronaut-grid.txt", "cat-grid.txt"],
    );
    let state = http(port, "GET", "/api/state", &[("Cookie", &cookie)], b"").json();
    assert_eq!(
        (state["kind"].as_str(), state["cols"].as_u64()),
        (Some("grid"), Some(9))
    );
    let mut pairs = state["pairs"].as_array().unwrap().clone();
    assert_eq!(pairs.len(), 81);
    let mesh = post(
        port,
        &cookie,
        "/api/mesh",
        &serde_json::json!({"pairs": pairs}),
    )
    .json();
    assert_eq!(mesh["edges"].as_array().unwrap().len(), 2 * 9 * 8);
    let preview = post(
        port,
        &cookie,
        "/api/preview",
        &serde_json::json!({"t": 0.4, "pairs": pairs}),
    );
    let ga = d.path().join("astronaut-grid.txt");
    let gb = d.path().join("cat-grid.txt");
    assert!(
        preview.body == morph_at(d.path(), &["--grid-a", s(&ga), "--grid-b", s(&gb)]),
        "the grid preview differs from morph --at"
    );
    let mut fewer = pairs.clone();
    fewer.pop();
    assert_eq!(
        post(
            port,
            &cookie,
            "/api/save",
            &serde_json::json!({"pairs": fewer})
        )
        .status,
        422
    );
    let before = std::fs::read_to_string(&gb).unwrap();
    pairs[40]["b"] = serde_json::json!([250.5, 251]);
    assert_eq!(
        post(
            port,
            &cookie,
            "/api/save",
            &serde_json::json!({"pairs": pairs})
        )
        .status,
        200
    );
    let after = std::fs::read_to_string(&gb).unwrap();
    let changed: Vec<(&str, &str)> = before
        .lines()
        .zip(after.lines())
        .filter(|(x, y)| x != y)
        .collect();
    assert_eq!(changed.len(), 1, "{changed:?}");
    assert!(changed[0].1.starts_with("250.5 251"));
    assert_eq!(
        std::fs::read(&ga).unwrap(),
        std::fs::read(sample("astronaut-grid.txt")).unwrap()
    );

    // Lines: the preview is morph --lines-a/--lines-b; a new line is appended to both files.
    let d = tmp();
    let (port, cookie) = serve_files(d.path(), Files::Lines, ["astronaut.lines", "cat.lines"]);
    let state = http(port, "GET", "/api/state", &[("Cookie", &cookie)], b"").json();
    assert_eq!(state["kind"].as_str(), Some("lines"));
    let mut pairs = state["pairs"].as_array().unwrap().clone();
    assert_eq!(pairs.len(), 30, "15 lines, two ends each");
    let la = d.path().join("astronaut.lines");
    let lb = d.path().join("cat.lines");
    let preview = post(
        port,
        &cookie,
        "/api/preview",
        &serde_json::json!({"t": 0.4, "pairs": pairs}),
    );
    assert!(
        preview.body == morph_at(d.path(), &["--lines-a", s(&la), "--lines-b", s(&lb)]),
        "the lines preview differs from morph --at"
    );
    assert_eq!(
        post(
            port,
            &cookie,
            "/api/save",
            &serde_json::json!({"pairs": pairs})
        )
        .status,
        200
    );
    assert_eq!(
        std::fs::read(&la).unwrap(),
        std::fs::read(sample("astronaut.lines")).unwrap()
    );
    pairs.push(serde_json::json!({"from": null, "a": [100, 400], "b": [110, 410]}));
    pairs.push(serde_json::json!({"from": null, "a": [150, 420], "b": [160, 430]}));
    assert_eq!(
        post(
            port,
            &cookie,
            "/api/save",
            &serde_json::json!({"pairs": pairs})
        )
        .status,
        200
    );
    let a = warpmorph_core::records::lines::LineFile::read(&la).unwrap();
    let b = warpmorph_core::records::lines::LineFile::read(&lb).unwrap();
    assert_eq!((a.segments.len(), b.segments.len()), (16, 16));
    let last = b.segments[15];
    assert_eq!(
        (last.p.x, last.p.y, last.q.x, last.q.y),
        (110.0, 410.0, 160.0, 430.0)
    );
    // A line with one end is refused.
    pairs.pop();
    assert_eq!(
        post(
            port,
            &cookie,
            "/api/save",
            &serde_json::json!({"pairs": pairs})
        )
        .status,
        422
    );
}
