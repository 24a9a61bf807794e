//! Deformers on images: identity, goldens, the command line.

use crate::cli::{assert_bad, run, s, tmp};
use crate::common::{pattern, sample};
use warpmorph_core::deform::{Ffd, Frame, Lattice};
use warpmorph_core::geom::{Point, Vec2};
use warpmorph_core::records::grid::GridFile;
use warpmorph_core::{warp_image, Map};
use warpmorph_io::ReadRecord;

#[test]
fn identity_deformers_return_the_image_bit_for_bit_from_the_command_line() {
    let d = tmp();
    let img = d.path().join("i.png");
    pattern(70, 50, true).save(&img).unwrap();
    let g = d.path().join("g.txt");
    assert!(
        run(&["grid", s(&img), "--cols", "4", "--rows", "3", "-o", s(&g)])
            .status
            .success()
    );
    let out = d.path().join("o.png");
    let r = run(&[
        "deform",
        s(&img),
        "--lattice",
        s(&g),
        s(&g),
        "--pull",
        "20,20",
        "--by",
        "0,0",
        "-o",
        s(&out),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(image::open(&out).unwrap().to_rgba8() == pattern(70, 50, true));
    let frames = d.path().join("f");
    let moved = d.path().join("m.txt");
    std::fs::write(
        &moved,
        std::fs::read_to_string(&g)
            .unwrap()
            .replacen("23 0\n", "23 6\n", 1),
    )
    .unwrap();
    let r = run(&[
        "deform",
        s(&img),
        "--lattice",
        s(&g),
        s(&moved),
        "--frames",
        "3",
        "--out",
        s(&frames),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    assert!(
        image::open(frames.join("frame_0000.png"))
            .unwrap()
            .to_rgba8()
            == pattern(70, 50, true)
    );
    assert!(
        image::open(frames.join("frame_0002.png"))
            .unwrap()
            .to_rgba8()
            != pattern(70, 50, true)
    );
}

#[test]
fn bad_deformers_are_refused_in_one_line() {
    let d = tmp();
    let img = d.path().join("i.png");
    pattern(40, 30, false).save(&img).unwrap();
    let out = d.path().join("o.png");
    let small = d.path().join("small.txt");
    std::fs::write(&small, "grid 2 2\n0 0\n20 0\n0 20\n20 20\n").unwrap();
    let other = d.path().join("other.txt");
    std::fs::write(&other, "grid 3 2\n0 0\n20 0\n39 0\n0 29\n20 29\n39 29\n").unwrap();
    let one = d.path().join("one.txt");
    std::fs::write(&one, "5 5\n").unwrap();
    let cases: Vec<(Vec<&str>, Vec<&str>)> = vec![
        (vec!["--lattice", s(&small), s(&small)], vec![]), // identity: nothing to refuse
        (vec!["--lattice", s(&small), s(&other)], vec!["same size"]),
        (
            vec!["--ffd", s(&small), "--frame", "0,0,1,1,2,2"],
            vec!["degenerate"],
        ),
        (vec!["--ffd", s(&small)], vec!["--frame"]),
        (
            vec!["--polyline", s(&one), s(&one)],
            vec!["at least 2 points"],
        ),
        (
            vec!["--pull", "3,3", "--by", "1,1", "--power", "-2"],
            vec!["power k must be >= 0"],
        ),
        (vec!["--pull", "3,3"], vec!["--by"]),
        (vec!["--pull", "3,x", "--by", "1,1"], vec!["--pull '3,x'"]),
        (
            vec!["--ffd-inner", s(&small), "--frame", "0,0,1,0,0,1"],
            vec!["must follow the --ffd"],
        ),
    ];
    for (extra, needles) in cases {
        let mut args = vec!["deform", s(&img)];
        args.extend(&extra);
        args.extend(["-o", s(&out)]);
        let r = run(&args);
        if needles.is_empty() {
            assert!(r.status.success());
            std::fs::remove_file(&out).unwrap();
        } else {
            assert_bad(&r, &needles, &out);
        }
    }
    // A moved lattice that does not cover the image: every pixel must lie in a cell.
    let moved = d.path().join("moved.txt");
    std::fs::write(&moved, "grid 2 2\n1 1\n20 0\n0 20\n20 20\n").unwrap();
    let r = run(&[
        "deform",
        s(&img),
        "--lattice",
        s(&small),
        s(&moved),
        "-o",
        s(&out),
    ]);
    assert_bad(&r, &["outside every cell", "warpmorph grid"], &out);
}

#[test]
fn sample_lattice_and_ffd_match_their_golden_images() {
    let img = warpmorph_io::image::load(&sample("astronaut.png"))
        .unwrap()
        .image;
    let grid = |n: &str| GridFile::read(&sample(n)).unwrap().grid;
    let lat = Lattice::new(
        grid("astronaut-lattice.txt"),
        grid("astronaut-lattice-moved.txt"),
    )
    .unwrap();
    let frame = Frame::new(
        Point::new(150.0, 10.0),
        Vec2::new(160.0, 0.0),
        Vec2::new(0.0, 180.0),
    )
    .unwrap();
    let g = grid("astronaut-ffd.txt");
    let ffd = Ffd::new(frame, g.cols() - 1, g.rows() - 1, g.points().to_vec()).unwrap();
    let maps: [(&str, Box<dyn Map>); 2] = [
        ("deform_lattice", Box::new(lat)),
        ("deform_ffd", Box::new(ffd)),
    ];
    for (name, map) in maps {
        let out = warp_image(&img, &map, &Default::default()).unwrap();
        crate::golden::check_golden(name, &out, 0);
    }
}
