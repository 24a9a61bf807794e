//! The editor's preview latency: POST /api/preview on the samples (512²), as the page sends it
//! when the t slider stops, from the request to the last byte of the PNG (target: 100 ms).
//!
//! `cargo bench --bench edit`

use std::io::{Read, Write};
use std::net::TcpStream;
use std::path::Path;
use std::time::{Duration, Instant};
use warpmorph_edit::{EditServer, Session};

fn request(port: u16, req: &str) -> (String, Vec<u8>) {
    let mut s = TcpStream::connect(("127.0.0.1", port)).unwrap();
    s.write_all(req.as_bytes()).unwrap();
    let mut raw = Vec::new();
    s.read_to_end(&mut raw).unwrap();
    let split = raw.windows(4).position(|w| w == b"\r\n\r\n").unwrap();
    (
        String::from_utf8_lossy(&raw[..split]).to_string(),
        raw[split + 4..].to_vec(),
    )
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("samples");
    let dir = tempfile::tempdir().unwrap();
    for f in ["astronaut.txt", "cat.txt"] {
        std::fs::copy(root.join(f), dir.path().join(f)).unwrap();
    }
    let session = Session::open(
        [&root.join("astronaut.png"), &root.join("cat.png")],
        [
            &dir.path().join("astronaut.txt"),
            &dir.path().join("cat.txt"),
        ],
        warpmorph_edit::Files::Points,
        false,
        1 << 28,
    )
    .unwrap();
    let pairs: Vec<String> = session
        .pairs()
        .iter()
        .map(|p| {
            format!(
                "{{\"from\":{},\"a\":[{},{}],\"b\":[{},{}]}}",
                p.from.unwrap(),
                p.a.x,
                p.a.y,
                p.b.x,
                p.b.y
            )
        })
        .collect();
    let server = EditServer::start(session, 0, Duration::from_secs(60)).unwrap();
    let (port, url) = (server.port(), server.url());
    std::thread::spawn(move || server.run());
    let host = format!("127.0.0.1:{port}");
    let path = &url[url.find("/?").unwrap()..];
    let (head, _) = request(
        port,
        &format!("GET {path} HTTP/1.1\r\nHost: {host}\r\nConnection: close\r\n\r\n"),
    );
    let cookie = head
        .lines()
        .find_map(|l| l.strip_prefix("Set-Cookie: "))
        .unwrap()
        .split(';')
        .next()
        .unwrap()
        .to_string();
    let mut times = Vec::new();
    for k in 0..21 {
        let body = format!(
            "{{\"t\":{},\"pairs\":[{}]}}",
            k as f64 / 20.0,
            pairs.join(",")
        );
        let req = format!(
            "POST /api/preview HTTP/1.1\r\nHost: {host}\r\nOrigin: http://{host}\r\nCookie: {cookie}\r\nContent-Type: application/json\r\nContent-Length: {}\r\nConnection: close\r\n\r\n{body}",
            body.len()
        );
        let t = Instant::now();
        let (head, png) = request(port, &req);
        times.push(t.elapsed().as_secs_f64() * 1000.0);
        assert!(head.starts_with("HTTP/1.1 200"), "{head}");
        assert!(png.len() > 1000);
    }
    times.sort_by(f64::total_cmp);
    println!(
        "preview of the sample morph (512², 43 pairs) through the API, {} threads: median {:.1} ms, max {:.1} ms over 21 requests (target 100 ms; the page adds a 30 ms debounce)",
        rayon::current_num_threads(),
        times[times.len() / 2],
        times[times.len() - 1]
    );
}
