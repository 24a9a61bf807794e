//! The editor's HTTP server (tiny_http: a small synchronous server, no async runtime, enough
//! for one local user): bound to 127.0.0.1 only; a random token in the printed URL, exchanged on
//! the first load for an HttpOnly SameSite=Strict cookie that every later request must carry;
//! the Host header must name this server (against DNS rebinding) and POSTs must carry its
//! Origin; only the embedded page, the two images and the JSON API are served; request bodies
//! are limited; it stops after `idle` without requests.

use super::session::{Kind, MeshView, Pair, Session};
use serde::{Deserialize, Serialize};
use std::io::Read;
use std::time::{Duration, Instant};
use tiny_http::{Header, Method, Request, Response, Server};
use warpmorph_core::error::Error;
use warpmorph_core::geom::Point;

static INDEX: &str = include_str!("assets/index.html");
static APP_JS: &str = include_str!("assets/app.js");
static APP_CSS: &str = include_str!("assets/app.css");

/// Largest request body accepted, bytes.
pub const MAX_BODY: usize = 4 << 20;

const COOKIE: &str = "warpmorph_token";

/// A running editor.
///
/// ```
/// use warpmorph_edit::{EditServer, Files, Session};
/// let dir = tempfile::tempdir().unwrap();
/// let (a, b) = (dir.path().join("a.png"), dir.path().join("b.png"));
/// image::RgbaImage::from_pixel(32, 32, image::Rgba([200, 0, 0, 255])).save(&a).unwrap();
/// image::RgbaImage::from_pixel(32, 32, image::Rgba([0, 0, 200, 255])).save(&b).unwrap();
/// let (pa, pb) = (dir.path().join("a.txt"), dir.path().join("b.txt"));
/// std::fs::write(&pa, "# eyes and mouth\n10 10\n22 10\n16 24\n").unwrap();
/// std::fs::write(&pb, "11 9\n21 11\n16 22\n").unwrap();
/// let session = Session::open([&a, &b], [&pa, &pb], Files::Points, false, 1 << 20).unwrap();
/// let server = EditServer::start(session, 0, std::time::Duration::from_secs(1)).unwrap();
/// assert!(server.url().starts_with(&format!("http://127.0.0.1:{}/?token=", server.port())));
/// ```
pub struct EditServer {
    server: Server,
    port: u16,
    token: String,
    session: Session,
    idle: Duration,
}

/// 128 random bits as hex, from the operating system's random source.
fn random_token() -> Result<String, Error> {
    let mut bytes = [0u8; 16];
    getrandom::fill(&mut bytes).map_err(|e| {
        warpmorph_core::error::Invalid::Combination(format!(
            "no random bits for the editor's token: {e}"
        ))
    })?;
    Ok(bytes.iter().map(|b| format!("{b:02x}")).collect())
}

fn header(name: &str, value: &str) -> Header {
    Header::from_bytes(name.as_bytes(), value.as_bytes()).expect("valid header")
}

fn text(status: u16, body: &str) -> Response<std::io::Cursor<Vec<u8>>> {
    Response::from_string(body)
        .with_status_code(status)
        .with_header(header("Content-Type", "text/plain; charset=utf-8"))
}

fn json_response(v: &impl Serialize) -> Response<std::io::Cursor<Vec<u8>>> {
    let body = serde_json::to_string(v).expect("plain data serializes");
    Response::from_string(body)
        .with_header(header("Content-Type", "application/json"))
        .with_header(header("Cache-Control", "no-store"))
}

/// A pair as the page holds it: `{"from": i | null, "a": [x, y], "b": [x, y]}`.
#[derive(Serialize, Deserialize)]
struct PairJson {
    #[serde(default)]
    from: Option<usize>,
    a: [f64; 2],
    b: [f64; 2],
}

impl From<&Pair> for PairJson {
    fn from(p: &Pair) -> PairJson {
        PairJson {
            from: p.from,
            a: [p.a.x, p.a.y],
            b: [p.b.x, p.b.y],
        }
    }
}

fn pairs_json(pairs: &[Pair]) -> Vec<PairJson> {
    pairs.iter().map(PairJson::from).collect()
}

/// A request's body: the pairs, and the time of a preview.
#[derive(Deserialize)]
struct Body {
    pairs: Vec<PairJson>,
    #[serde(default)]
    t: Option<f64>,
}

/// `GET /api/state`.
#[derive(Serialize)]
struct StateJson {
    kind: &'static str,
    cols: usize,
    rows: usize,
    width: u32,
    height: u32,
    files: [String; 2],
    pairs: Vec<PairJson>,
}

/// `POST /api/mesh`: the mesh, or why there is none.
#[derive(Serialize)]
#[serde(untagged)]
enum MeshJson {
    Mesh {
        a: Vec<[f64; 2]>,
        b: Vec<[f64; 2]>,
        triangles: Vec<[u32; 3]>,
        folds: Vec<[u32; 3]>,
        edges: Vec<[u32; 2]>,
    },
    Error {
        error: String,
    },
}

impl From<MeshView> for MeshJson {
    fn from(m: MeshView) -> MeshJson {
        let xy = |v: Vec<Point>| v.into_iter().map(|p| [p.x, p.y]).collect();
        MeshJson::Mesh {
            a: xy(m.a),
            b: xy(m.b),
            triangles: m.triangles,
            folds: m.folds,
            edges: m.edges,
        }
    }
}

/// `POST /api/save`: the pairs renumbered in file order.
#[derive(Serialize)]
struct SavedJson {
    saved: bool,
    pairs: Vec<PairJson>,
}

/// The pairs of a request body, checked: loaded pairs (`from` a loaded index) first, in
/// their order, then new ones (`from` null).
fn parse_pairs(body: &Body, loaded: usize) -> Result<Vec<Pair>, String> {
    let mut out = Vec::with_capacity(body.pairs.len());
    let (mut last_from, mut new_seen) = (None, false);
    for (i, p) in body.pairs.iter().enumerate() {
        match p.from {
            Some(f) if f >= loaded => {
                return Err(format!("pair {}: 'from' is not a loaded pair", i + 1))
            }
            Some(f) if new_seen || last_from.is_some_and(|l| f <= l) => {
                return Err(format!(
                    "pair {}: loaded pairs come first, in their order, then new ones",
                    i + 1
                ))
            }
            Some(f) => last_from = Some(f),
            None => new_seen = true,
        }
        out.push(Pair {
            from: p.from,
            a: Point::new(p.a[0], p.a[1]),
            b: Point::new(p.b[0], p.b[1]),
        });
    }
    Ok(out)
}

impl EditServer {
    /// Binds 127.0.0.1:`port` (0: any free port) for `session`.
    pub fn start(session: Session, port: u16, idle: Duration) -> Result<EditServer, Error> {
        let server = Server::http(("127.0.0.1", port)).map_err(|e| {
            warpmorph_core::error::Invalid::Combination(format!(
                "cannot listen on 127.0.0.1:{port}: {e}"
            ))
        })?;
        let port = server
            .server_addr()
            .to_ip()
            .map(|a| a.port())
            .unwrap_or(port);
        Ok(EditServer {
            server,
            port,
            token: random_token()?,
            session,
            idle,
        })
    }

    /// The port listened on.
    pub fn port(&self) -> u16 {
        self.port
    }

    /// The address to open, token included.
    pub fn url(&self) -> String {
        format!("http://127.0.0.1:{}/?token={}", self.port, self.token)
    }

    /// Serves until `idle` passes without a request.
    pub fn run(mut self) {
        let mut last = Instant::now();
        loop {
            match self.server.recv_timeout(Duration::from_millis(500)) {
                Ok(Some(req)) => {
                    last = Instant::now();
                    self.handle(req);
                }
                Ok(None) => {
                    if last.elapsed() >= self.idle {
                        return;
                    }
                }
                Err(_) => return,
            }
        }
    }

    fn allowed_host(&self, host: &str) -> bool {
        host == format!("127.0.0.1:{}", self.port) || host == format!("localhost:{}", self.port)
    }

    fn handle(&mut self, mut req: Request) {
        let response = self.respond(&mut req);
        let _ = req.respond(response);
    }

    /// The answer to `req`: refused unless it passes [`EditServer::admit`], then routed.
    fn respond(&mut self, req: &mut Request) -> Response<std::io::Cursor<Vec<u8>>> {
        let url = req.url().to_string();
        let (path, query) = url.split_once('?').unwrap_or((&url, ""));
        if let Err(refusal) = self.admit(req, path, query) {
            return refusal;
        }
        match (req.method(), path) {
            (Method::Get, "/") => Response::from_string(INDEX)
                .with_header(header("Content-Type", "text/html; charset=utf-8"))
                .with_header(header(
                    "Content-Security-Policy",
                    "default-src 'self'; img-src 'self' blob:",
                )),
            (Method::Get, "/app.js") => Response::from_string(APP_JS)
                .with_header(header("Content-Type", "text/javascript; charset=utf-8")),
            (Method::Get, "/app.css") => {
                Response::from_string(APP_CSS).with_header(header("Content-Type", "text/css"))
            }
            (Method::Get, "/image/a") | (Method::Get, "/image/b") => {
                match self.session.image_png(usize::from(path.ends_with('b'))) {
                    Ok(bytes) => {
                        Response::from_data(bytes).with_header(header("Content-Type", "image/png"))
                    }
                    Err(e) => text(500, &e.to_string()),
                }
            }
            (Method::Get, "/api/state") => self.state(),
            (Method::Post, "/api/mesh" | "/api/preview" | "/api/save") => self.post(req, path),
            _ => text(404, "not found"),
        }
    }

    /// Refuses a request from elsewhere: an unknown Host, a path that climbs, no token cookie
    /// (the first load with the token in its URL is answered with the cookie), a POST from a
    /// foreign Origin.
    fn admit(
        &self,
        req: &Request,
        path: &str,
        query: &str,
    ) -> Result<(), Response<std::io::Cursor<Vec<u8>>>> {
        let get = |name: &str| {
            req.headers()
                .iter()
                .find(|h| h.field.as_str().as_str().eq_ignore_ascii_case(name))
                .map(|h| h.value.as_str().to_string())
        };
        if !self.allowed_host(&get("Host").unwrap_or_default()) {
            return Err(text(403, "forbidden: unknown Host"));
        }
        if path.contains("..") || path.contains('\\') || path.contains("%2") {
            return Err(text(400, "bad path"));
        }
        let cookie_ok = get("Cookie").is_some_and(|c| {
            c.split(';')
                .filter_map(|kv| kv.trim().split_once('='))
                .any(|(k, v)| k == COOKIE && v == self.token)
        });
        // The first load: the token in the URL becomes the cookie, and the URL loses it.
        if *req.method() == Method::Get && path == "/" {
            let token = query
                .split('&')
                .filter_map(|kv| kv.split_once('='))
                .find(|(k, _)| *k == "token")
                .map(|(_, v)| v);
            if token == Some(self.token.as_str()) {
                return Err(Response::from_string("")
                    .with_status_code(303)
                    .with_header(header("Location", "/"))
                    .with_header(header(
                        "Set-Cookie",
                        &format!("{COOKIE}={}; HttpOnly; SameSite=Strict; Path=/", self.token),
                    )));
            }
        }
        if !cookie_ok {
            return Err(text(
                403,
                "forbidden: open the address warpmorph edit printed (with its token)",
            ));
        }
        if *req.method() == Method::Post {
            let origin = get("Origin").unwrap_or_default();
            let ok = origin
                .strip_prefix("http://")
                .is_some_and(|h| self.allowed_host(h));
            if !ok {
                return Err(text(403, "forbidden: foreign Origin"));
            }
        }
        Ok(())
    }

    /// `GET /api/state`: the files, the images' size and the pairs.
    fn state(&self) -> Response<std::io::Cursor<Vec<u8>>> {
        let (w, h) = self.session.size();
        let [fa, fb] = self.session.files();
        let (kind, cols, rows) = match self.session.kind() {
            Kind::Points => ("points", 0, 0),
            Kind::Grid { cols, rows } => ("grid", cols, rows),
            Kind::Lines => ("lines", 0, 0),
        };
        json_response(&StateJson {
            kind,
            cols,
            rows,
            width: w,
            height: h,
            files: [fa.display().to_string(), fb.display().to_string()],
            pairs: pairs_json(self.session.pairs()),
        })
    }

    /// `POST /api/mesh`, `/api/preview`, `/api/save` of the pairs in the body.
    fn post(&mut self, req: &mut Request, path: &str) -> Response<std::io::Cursor<Vec<u8>>> {
        let body = match read_body(req) {
            Ok(b) => b,
            Err(r) => return r,
        };
        let pairs = match parse_pairs(&body, self.session.pairs().len()) {
            Ok(p) => p,
            Err(e) => return text(400, &e),
        };
        match path {
            "/api/mesh" => match self.session.mesh(&pairs) {
                Ok(m) => json_response(&MeshJson::from(m)),
                Err(e) => json_response(&MeshJson::Error {
                    error: e.to_string(),
                }),
            },
            "/api/preview" => {
                let t = body.t.unwrap_or(0.5);
                match self.session.preview(&pairs, t) {
                    Ok(png) => Response::from_data(png)
                        .with_header(header("Content-Type", "image/png"))
                        .with_header(header("Cache-Control", "no-store")),
                    Err(e) => text(422, &e.to_string()),
                }
            }
            _ => match self.session.save(&pairs) {
                Ok(()) => json_response(&SavedJson {
                    saved: true,
                    pairs: pairs_json(self.session.pairs()),
                }),
                Err(e) => text(422, &e.to_string()),
            },
        }
    }
}

/// A request's JSON body, at most [`MAX_BODY`] bytes.
fn read_body(req: &mut Request) -> Result<Body, Response<std::io::Cursor<Vec<u8>>>> {
    if req.body_length().is_some_and(|n| n > MAX_BODY) {
        return Err(text(413, "request too large"));
    }
    let mut buf = Vec::new();
    let n = req
        .as_reader()
        .take(MAX_BODY as u64 + 1)
        .read_to_end(&mut buf)
        .map_err(|_| text(400, "unreadable body"))?;
    if n > MAX_BODY {
        return Err(text(413, "request too large"));
    }
    serde_json::from_slice(&buf).map_err(|e| text(400, &format!("bad JSON: {e}")))
}
