//! The inerter drawn from its geometry (Fig. 1 of the paper): a section through the axis, to
//! scale — the cylinder (radius r2) with the piston and the through rod (r1), the helical
//! channel (tube radius r3) coiled at helix radius r4 with pitch h for n turns, and the two
//! transition sections (length l0, drawn schematically) joining the cylinder's ends to it.
use super::{GREY, INK, SKY};
use crate::inerter::Geometry;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};

const OIL: RGBColor = RGBColor(214, 234, 248);
const STEEL: RGBColor = RGBColor(140, 146, 158);

/// Draws `g` on `root`; `scale` is the device pixel ratio.
pub fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, scale: f64, g: &Geometry) -> Result<(), String> {
    let (tx, w, h, y) = super::begin(root, scale, "Section through the inerter, to scale (transition sections schematic)")?;
    let s = tx.scale;
    let px = |v: f64| (v * s).round() as i32;
    let pad = px(6.0);
    // The key: every dimension with its value, wrapped over as many rows as the width needs.
    let key_style = tx.style(11.0, &INK, HPos::Left, VPos::Top);
    let mm = |v: f64| format!("{} mm", super::format::readout(v * 1000.0));
    let key = [
        format!("r1 rod {}", mm(g.r1)),
        format!("r2 cylinder {}", mm(g.r2)),
        format!("r3 channel {}", mm(g.r3)),
        format!("r4 helix {}", mm(g.r4)),
        format!("h pitch {}", mm(g.pitch)),
        format!("n {} turns", super::format::readout(g.turns)),
        format!("l0 transition {}", mm(g.l0)),
    ];
    let lh = tx.size("Ag", &key_style).1;
    let mut rows: Vec<Vec<(i32, String)>> = vec![Vec::new()];
    let mut x = pad;
    for k in &key {
        let kw = tx.size(k, &key_style).0;
        if x > pad && x + kw > w - pad {
            rows.push(Vec::new());
            x = pad;
        }
        rows.last_mut().unwrap().push((x, tx.fit(k, w - 2 * pad, &key_style)));
        x += kw + px(14.0);
    }
    let key_top = h - pad - rows.len() as i32 * (lh + px(3.0));
    for (i, row) in rows.iter().enumerate() {
        for (x, k) in row {
            tx.draw(k, &key_style, (*x, key_top + i as i32 * (lh + px(3.0))))?;
        }
    }
    let (top, bottom) = (y + px(4.0), key_top - px(8.0));
    if bottom - top < px(60.0) {
        return Err(format!("a {w}×{h} px canvas is too small for the device"));
    }

    // World (metres): x along the axis, y radial. Cylinder 0..lc, coils from h/2.
    let coils = g.turns.max(1.0).ceil() as usize;
    let lh_coil = g.turns * g.pitch;
    let lc = lh_coil + g.pitch;
    let (wx0, wx1) = (-0.22 * lc, 1.22 * lc);
    let half = (g.r4 + g.r3) * 1.08;
    // Room above the coils for the r3 and h tags, below for n.
    let avail_h = (bottom - top - px(36.0)) as f64;
    let k = ((w - 2 * pad) as f64 / (wx1 - wx0)).min(avail_h / (2.0 * half));
    let cx = w as f64 / 2.0 - k * (wx0 + wx1) / 2.0;
    let cy = top as f64 + px(24.0) as f64 + avail_h / 2.0;
    let p = |x: f64, y: f64| ((cx + k * x).round() as i32, (cy - k * y).round() as i32);
    let e = |r: Result<(), DrawingAreaErrorKind<DB::ErrorType>>| r.map_err(|e| e.to_string());

    // Cylinder with oil, rod through it, piston in the middle.
    e(root.draw(&Rectangle::new([p(0.0, g.r2), p(lc, -g.r2)], OIL.filled())))?;
    e(root.draw(&Rectangle::new([p(0.0, g.r2), p(lc, -g.r2)], INK.stroke_width(px(1.5).max(1) as u32))))?;
    e(root.draw(&Rectangle::new([p(wx0 * 0.9, g.r1), p(wx1 * 0.98, -g.r1)], STEEL.filled())))?;
    let tp = (0.06 * lc).max(2.0 * g.r3);
    e(root.draw(&Rectangle::new([p(lc / 2.0 - tp / 2.0, g.r2), p(lc / 2.0 + tp / 2.0, -g.r2)], GREY.filled())))?;
    // Transition sections: from each end of the cylinder out to the first and last turn.
    let tube = SKY.stroke_width((2.0 * g.r3 * k).round().max(1.0) as u32);
    let first = g.pitch / 2.0;
    let last = first + (coils.saturating_sub(1)) as f64 * g.pitch;
    e(root.draw(&PathElement::new(vec![p(0.02 * lc, g.r2), p(-0.08 * lc, g.r2 + 0.5 * (g.r4 - g.r2)), p(first, g.r4)], tube)))?;
    e(root.draw(&PathElement::new(
        vec![p(0.98 * lc, -g.r2), p(1.08 * lc, -g.r2 - 0.5 * (g.r4 - g.r2)), p(last + g.pitch / 2.0, -g.r4)],
        tube,
    )))?;
    // The helix: the near half of each turn as a line, the channel cut at the top and bottom.
    let thin = SKY.mix(0.6).stroke_width(px(1.0).max(1) as u32);
    for i in 0..coils {
        let xt = first + i as f64 * g.pitch;
        e(root.draw(&PathElement::new(vec![p(xt, g.r4), p(xt + g.pitch / 2.0, -g.r4)], thin)))?;
    }
    let rr = ((g.r3 * k).round() as i32).max(1);
    for i in 0..coils {
        let xt = first + i as f64 * g.pitch;
        for (xc, yc) in [(xt, g.r4), (xt + g.pitch / 2.0, -g.r4)] {
            e(root.draw(&Circle::new(p(xc, yc), rr, SKY.filled())))?;
            e(root.draw(&Circle::new(p(xc, yc), rr, INK.stroke_width(1))))?;
        }
    }
    // Dimension lines from the axis, with their tags where they fit.
    let dim = INK.stroke_width(px(1.0).max(1) as u32);
    e(root.draw(&PathElement::new(vec![p(wx0 * 0.95, 0.0), p(wx1 * 0.99, 0.0)], GREY.mix(0.7).stroke_width(1))))?;
    let tag = tx.style(12.0, &INK, HPos::Center, VPos::Bottom);
    let mut placed: Vec<(i32, i32, i32, i32)> = Vec::new();
    // Draws a tag at the first of `ats` (bottom centres) where it fits; says whether it did, so
    // a mark that belongs to the tag (the pitch bar) is drawn only with it.
    let mut put = |text: &str, ats: &[(i32, i32)]| -> Result<bool, String> {
        let (tw, th) = tx.size(text, &tag);
        for &at in ats {
            let bx = (at.0 - tw / 2, at.1 - th, at.0 + tw / 2 + 1, at.1);
            let clear = bx.0 >= 0 && bx.1 >= top && bx.2 <= w && bx.3 <= bottom + px(6.0);
            if clear && placed.iter().all(|o| bx.2 <= o.0 || o.2 <= bx.0 || bx.3 <= o.1 || o.3 <= bx.1) {
                placed.push(bx);
                tx.draw(text, &tag, at)?;
                return Ok(true);
            }
        }
        Ok(false)
    };
    for (name, r, xf) in [("r1", g.r1, -0.18), ("r2", g.r2, -0.12), ("r4", g.r4, -0.05)] {
        let x = xf * lc;
        e(root.draw(&PathElement::new(vec![p(x, 0.0), p(x, r)], dim)))?;
        e(root.draw(&PathElement::new(vec![(p(x, r).0 - px(3.0), p(x, r).1), (p(x, r).0 + px(3.0), p(x, r).1)], dim)))?;
        // Above the bar's end, else beside it (on a phone r1's tag takes r2's place above).
        let at = p(x, r);
        let (tw, th) = tx.size(name, &tag);
        let side = (tw / 2 + px(5.0), at.1 + th / 2);
        put(name, &[(at.0, at.1 - px(2.0)), (at.0 - side.0, side.1), (at.0 + side.0, side.1)])?;
    }
    let c3 = p(first + g.pitch * (coils / 2) as f64, g.r4 + g.r3);
    put("r3", &[(c3.0, c3.1 - px(2.0))])?;
    if coils >= 2 {
        let (a, b) = (p(first, g.r4 + g.r3), p(first + g.pitch, g.r4 + g.r3));
        let yb = a.1 - px(14.0);
        // The bar only with its tag: a bar the tag was refused for reads as a stray "—".
        if put("h", &[((a.0 + b.0) / 2, yb - px(2.0))])? {
            e(root.draw(&PathElement::new(vec![(a.0, yb), (b.0, yb)], dim)))?;
        }
    }
    let l0 = p(-0.08 * lc, g.r2 + 0.5 * (g.r4 - g.r2));
    put("l0", &[(l0.0 - px(10.0), l0.1)])?;
    let nn = p(lc / 2.0, -g.r4 - g.r3);
    put(&format!("n = {}", super::format::readout(g.turns)), &[(nn.0, nn.1 + px(16.0))])?;
    root.present().map_err(|e| e.to_string())
}
