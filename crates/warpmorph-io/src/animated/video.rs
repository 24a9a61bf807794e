//! Video through an installed ffmpeg: raw RGB frames piped to its standard input while the
//! next frames are rendered. The codec follows the extension: `.mp4` / `.m4v` / `.mov` / `.mkv`
//! H.264 (libx264, yuv420p, `-preset veryfast` unless asked otherwise), `.webm` VP9
//! (libvpx-vp9). Odd sizes are padded to even with the background colour, which alpha is also
//! flattened onto; colours are converted with the BT.709 matrix and tagged BT.709.

use super::worker::Worker;
use crate::atomic::Reserved;
use crate::image::ImageIoError;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};

/// The video codecs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Codec {
    /// H.264 by libx264.
    H264,
    /// VP9 by libvpx-vp9.
    Vp9,
}

impl Codec {
    /// The codec of a file name's extension, if it names one.
    pub fn of(path: &Path) -> Option<Codec> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "mp4" | "m4v" | "mov" | "mkv" => Some(Codec::H264),
            "webm" => Some(Codec::Vp9),
            _ => None,
        }
    }

    fn encoder(self) -> &'static str {
        match self {
            Codec::H264 => "libx264",
            Codec::Vp9 => "libvpx-vp9",
        }
    }

    /// The default constant rate factor: visually lossless for H.264, good for VP9.
    pub fn default_crf(self) -> u8 {
        match self {
            Codec::H264 => 18,
            Codec::Vp9 => 31,
        }
    }

    fn muxer(path: &Path) -> &'static str {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
            .as_deref()
        {
            Some("webm") => "webm",
            Some("mkv") => "matroska",
            Some("mov") => "mov",
            _ => "mp4",
        }
    }
}

/// A video to write.
#[derive(Clone, Debug, PartialEq)]
pub struct VideoSpec {
    /// The file (its extension names the codec).
    pub path: PathBuf,
    /// Constant rate factor (lower: better and larger); default by codec.
    pub crf: Option<u8>,
    /// x264's preset (ultrafast ... veryslow).
    pub preset: String,
}

impl VideoSpec {
    /// A video at `path` with the default quality and `-preset veryfast`.
    pub fn new(path: impl Into<PathBuf>) -> VideoSpec {
        VideoSpec {
            path: path.into(),
            crf: None,
            preset: "veryfast".into(),
        }
    }
}

/// The ffmpeg that is run: `$WARPMORPH_FFMPEG`, else `ffmpeg` on the PATH.
pub fn ffmpeg() -> PathBuf {
    std::env::var_os("WARPMORPH_FFMPEG")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("ffmpeg"))
}

const PRESETS: [&str; 10] = [
    "ultrafast",
    "superfast",
    "veryfast",
    "faster",
    "fast",
    "medium",
    "slow",
    "slower",
    "veryslow",
    "placebo",
];

fn err(path: &Path, reason: impl std::fmt::Display) -> ImageIoError {
    ImageIoError::Write {
        file: warpmorph_core::fmt::display_name(path),
        reason: reason.to_string(),
    }
}

/// Checks, before any work, that the video can be made: the extension names a codec, the
/// settings are sane, ffmpeg runs and has the codec's encoder.
pub fn check(spec: &VideoSpec) -> Result<Codec, ImageIoError> {
    let path = &spec.path;
    if path.as_os_str() == "-" {
        return Err(ImageIoError::Write {
            file: "standard output".into(),
            reason:
                "a video is written by ffmpeg into a file of its own; name a .mp4 or .webm file"
                    .into(),
        });
    }
    if !cfg!(feature = "video") {
        return Err(err(
            path,
            "this build has no video output (the `video` feature of warpmorph-io is off)",
        ));
    }
    let codec = Codec::of(path).ok_or_else(|| {
        err(
            path,
            "cannot tell the video codec from the extension; name a .mp4 (H.264) or .webm (VP9) file",
        )
    })?;
    if let Some(c) = spec.crf {
        if c > 63 || (codec == Codec::H264 && c > 51) {
            return Err(err(
                path,
                format!("--crf {c} is out of range (H.264: 0-51, VP9: 0-63)"),
            ));
        }
    }
    if !PRESETS.contains(&spec.preset.as_str()) {
        return Err(err(
            path,
            format!(
                "--preset {}: not an x264 preset (one of {})",
                spec.preset,
                PRESETS.join(", ")
            ),
        ));
    }
    let exe = ffmpeg();
    let out = Command::new(&exe)
        .args(["-hide_banner", "-encoders"])
        .stdin(Stdio::null())
        .stderr(Stdio::null())
        .output()
        .map_err(|_| {
            err(
                path,
                format!(
                    "a video needs ffmpeg, and {} could not be run: install ffmpeg (e.g. apt-get install ffmpeg) or leave out --video",
                    exe.display()
                ),
            )
        })?;
    let list = String::from_utf8_lossy(&out.stdout);
    if !list.split_whitespace().any(|w| w == codec.encoder()) {
        return Err(err(
            path,
            format!(
                "{} has no {} encoder, which a .{} video needs",
                exe.display(),
                codec.encoder(),
                path.extension().and_then(|e| e.to_str()).unwrap_or("")
            ),
        ));
    }
    // ffmpeg writes a file of its own beside the target: the target must be a file that can be
    // replaced (not standard output or a device), in a folder that takes new files.
    Reserved::new(path).map_err(|e| err(path, warpmorph_core::fmt::io_reason(&e)))?;
    Ok(codec)
}

struct VideoState {
    spec: VideoSpec,
    codec: Codec,
    fps: f64,
    temp: Option<Reserved>,
    child: Option<Child>,
    stdin: Option<ChildStdin>,
    stderr: Option<std::thread::JoinHandle<String>>,
    size: (u32, u32),
}

impl VideoState {
    fn start(&mut self, w: u32, h: u32) -> Result<(), ImageIoError> {
        let path = self.spec.path.clone();
        let temp =
            Reserved::new(&path).map_err(|e| err(&path, warpmorph_core::fmt::io_reason(&e)))?;
        let (ew, eh) = super::yuv::even_size((w, h));
        let crf = self
            .spec
            .crf
            .unwrap_or(self.codec.default_crf())
            .to_string();
        let mut cmd = Command::new(ffmpeg());
        cmd.args(["-hide_banner", "-loglevel", "error", "-y"])
            .args(["-f", "rawvideo", "-pixel_format", "yuv420p"])
            .args(["-video_size", &format!("{ew}x{eh}")])
            .args(["-framerate", &format!("{}", self.fps)])
            .args(["-colorspace", "bt709", "-color_range", "tv"])
            .args(["-i", "pipe:0"])
            .args(["-c:v", self.codec.encoder(), "-crf", &crf]);
        match self.codec {
            Codec::H264 => cmd.args(["-preset", &self.spec.preset]),
            Codec::Vp9 => cmd.args([
                "-b:v",
                "0",
                "-deadline",
                "realtime",
                "-cpu-used",
                "8",
                "-row-mt",
                "1",
            ]),
        };
        cmd.args(["-colorspace", "bt709", "-color_primaries", "bt709"])
            .args(["-color_trc", "bt709", "-color_range", "tv"]);
        if Codec::muxer(&path) == "mp4" || Codec::muxer(&path) == "mov" {
            cmd.args(["-movflags", "+faststart"]);
        }
        cmd.args(["-f", Codec::muxer(&path)])
            .arg(temp.path())
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped());
        let mut child = cmd
            .spawn()
            .map_err(|e| err(&path, format!("ffmpeg could not be started: {e}")))?;
        self.stdin = child.stdin.take();
        let mut stderr = child.stderr.take().expect("piped");
        self.stderr = Some(std::thread::spawn(move || {
            let mut s = String::new();
            let _ = stderr.read_to_string(&mut s);
            s
        }));
        self.child = Some(child);
        self.temp = Some(temp);
        self.size = (w, h);
        Ok(())
    }

    /// ffmpeg's last complaint, or how it ended.
    fn failure(&mut self) -> String {
        let status = self.child.take().and_then(|mut c| c.wait().ok());
        let text = self
            .stderr
            .take()
            .and_then(|h| h.join().ok())
            .unwrap_or_default();
        let last = text.lines().rev().find(|l| !l.trim().is_empty());
        match (last, status) {
            (Some(l), _) => format!("ffmpeg failed: {}", l.trim()),
            (None, Some(s)) => format!("ffmpeg failed ({s})"),
            (None, None) => "ffmpeg failed".into(),
        }
    }

    fn push(&mut self, frame: &Frame) -> Result<(), ImageIoError> {
        let (size, yuv) = frame;
        if self.child.is_none() {
            self.start(size.0, size.1)?;
        }
        let path = self.spec.path.clone();
        if *size != self.size {
            return Err(err(
                &path,
                format!(
                    "a frame of {}x{} in a video of {}x{}",
                    size.0, size.1, self.size.0, self.size.1
                ),
            ));
        }
        let stdin = self.stdin.as_mut().expect("started");
        if stdin.write_all(yuv).is_err() {
            self.stdin = None;
            let why = self.failure();
            return Err(err(&path, why));
        }
        Ok(())
    }

    fn finish(mut self) -> Result<(), ImageIoError> {
        let path = self.spec.path.clone();
        if self.child.is_none() {
            return Err(err(&path, "no frames"));
        }
        self.stdin = None;
        let status = self
            .child
            .as_mut()
            .expect("started")
            .wait()
            .map_err(|e| err(&path, e))?;
        if !status.success() {
            let why = self.failure();
            return Err(err(&path, why));
        }
        self.child = None;
        let temp = self.temp.take().expect("started");
        temp.commit()
            .map_err(|e| err(&path, warpmorph_core::fmt::io_reason(&e)))
    }
}

impl Drop for VideoState {
    fn drop(&mut self) {
        self.stdin = None;
        if let Some(mut c) = self.child.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

/// A frame for the encoder: its size (before padding) and its YUV 4:2:0 planes
/// ([`super::yuv::yuv420`]).
pub type Frame = ((u32, u32), Vec<u8>);

/// Starts the writer of a video (ffmpeg starts with the first frame).
pub fn writer(spec: &VideoSpec, codec: Codec, fps: f64) -> Worker<Frame> {
    let state = VideoState {
        spec: spec.clone(),
        codec,
        fps,
        temp: None,
        child: None,
        stdin: None,
        stderr: None,
        size: (0, 0),
    };
    Worker::spawn(
        state,
        |s: &mut VideoState, frame: Frame| s.push(&frame),
        VideoState::finish,
    )
}
