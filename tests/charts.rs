//! The experiments' charts say what they show on their own: the SVG holds the title,
//! the axis titles, the tick labels and the legend as text, and the PNG has that text
//! drawn (with the embedded font) where it belongs.

use graspforge::render::charts::{HEIGHT, Spec, WIDTH, chart};

/// Fails naming the first of `texts` that the SVG lacks.
fn has_texts(svg: &str, texts: &[&str]) {
    for text in texts {
        assert!(svg.contains(text), "the SVG lacks {text:?}");
    }
}

/// Pixels in a box that are not near white.
fn inked(img: &image::RgbImage, x: std::ops::Range<u32>, y: std::ops::Range<u32>) -> usize {
    let mut n = 0;
    for yy in y {
        for xx in x.clone() {
            if img.get_pixel(xx, yy).0.iter().any(|&c| c < 160) {
                n += 1;
            }
        }
    }
    n
}

#[test]
fn a_bar_chart_has_its_title_axis_titles_ticks_and_legend() {
    let labels = vec!["DHC".to_string(), "SA".to_string(), "GA".to_string()];
    let spec = Spec::Bars {
        title: "Grasp metric after 600 evaluations",
        x_title: "optimizer",
        y_title: "mean grasp metric M",
        labels: &labels,
        bars: &[(83.5, 10.2), (88.1, 12.0), (95.0, 8.0)],
    };
    let c = chart(&spec);
    if let Ok(dir) = std::env::var("GRASPFORGE_CHART_DIR") {
        c.png.save(format!("{dir}/bars.png")).unwrap();
        std::fs::write(format!("{dir}/bars.svg"), &c.svg).unwrap();
    }
    has_texts(
        &c.svg,
        &[
            "Grasp metric after 600 evaluations",
            "mean grasp metric M",
            "optimizer",
            "\nDHC\n",
            "\nGA\n",
            "DHC: 83.5 ± 10.2",
            "\n80\n",
        ],
    );
    assert_eq!((c.png.width(), c.png.height()), (WIDTH, HEIGHT));
    // The title, across the top; the y-axis title, up the left edge.
    assert!(inked(&c.png, WIDTH / 4..3 * WIDTH / 4, 0..40) > 300, "no title drawn");
    assert!(
        inked(&c.png, 0..36, HEIGHT / 4..3 * HEIGHT / 4) > 200,
        "no y-axis title drawn"
    );
    // The same chart again is the same picture.
    assert_eq!(chart(&spec).png, c.png);
}

#[test]
fn a_log_log_chart_has_powers_of_ten_and_a_legend() {
    let series = vec![
        (
            "the paper".to_string(),
            vec![(453.0, 1.0), (3851.0, 2.0), (146147.0, 17.0)],
        ),
        (
            "graspforge".to_string(),
            vec![(453.0, 0.0117), (146147.0, 0.0618), (-1.0, 0.0)],
        ),
    ];
    let c = chart(&Spec::LogLog {
        title: "Time per grasp",
        x_title: "object triangles",
        y_title: "seconds per grasp",
        series: &series,
    });
    if let Ok(dir) = std::env::var("GRASPFORGE_CHART_DIR") {
        c.png.save(format!("{dir}/loglog.png")).unwrap();
        std::fs::write(format!("{dir}/loglog.svg"), &c.svg).unwrap();
    }
    has_texts(
        &c.svg,
        &[
            "Time per grasp",
            "object triangles",
            "seconds per grasp",
            "\nthe paper\n",
            "\ngraspforge\n",
            "\n1000\n",
            "\n100000\n",
            "\n0.01\n",
            "\n10\n",
        ],
    );
    // The x-axis title, along the bottom.
    assert!(
        inked(&c.png, WIDTH / 3..2 * WIDTH / 3, HEIGHT - 30..HEIGHT) > 150,
        "no x-axis title drawn"
    );
}
