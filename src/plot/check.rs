//! A drawing backend that forwards to another and records where every text landed (its box
//! from the backend's own size estimate and the text's anchor), so a test can check that no
//! text leaves the canvas and no two texts overlap.
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, VPos};
use plotters_backend::{BackendCoord, BackendTextStyle, DrawingErrorKind};
use std::cell::RefCell;
use std::rc::Rc;

/// A text as drawn: the string and its box (x0, y0, x1, y1) in backend pixels.
#[derive(Clone, Debug, PartialEq)]
pub struct TextBox {
    pub text: String,
    pub x0: i32,
    pub y0: i32,
    pub x1: i32,
    pub y1: i32,
}

impl TextBox {
    pub fn overlaps(&self, o: &TextBox) -> bool {
        self.x0 < o.x1 && o.x0 < self.x1 && self.y0 < o.y1 && o.y0 < self.y1
    }
}

pub struct TextRecorder<B: DrawingBackend> {
    pub inner: B,
    /// Shared, so it can be read after the backend went into a drawing area.
    pub texts: Rc<RefCell<Vec<TextBox>>>,
}

impl<B: DrawingBackend> TextRecorder<B> {
    pub fn new(inner: B) -> Self {
        Self { inner, texts: Rc::default() }
    }
}

/// The [`DrawingBackend`] methods a wrapping backend passes on unchanged to its field `$f`
/// (all but `draw_text` and `estimate_text_size`, which the wrappers change).
#[macro_export]
macro_rules! forward_drawing_backend {
    ($f:tt) => {
        fn get_size(&self) -> (u32, u32) {
            self.$f.get_size()
        }
        fn ensure_prepared(&mut self) -> Result<(), plotters_backend::DrawingErrorKind<Self::ErrorType>> {
            self.$f.ensure_prepared()
        }
        fn present(&mut self) -> Result<(), plotters_backend::DrawingErrorKind<Self::ErrorType>> {
            self.$f.present()
        }
        fn draw_pixel(
            &mut self,
            p: plotters_backend::BackendCoord,
            c: plotters_backend::BackendColor,
        ) -> Result<(), plotters_backend::DrawingErrorKind<Self::ErrorType>> {
            self.$f.draw_pixel(p, c)
        }
        fn draw_line<S: plotters_backend::BackendStyle>(
            &mut self,
            a: plotters_backend::BackendCoord,
            b: plotters_backend::BackendCoord,
            s: &S,
        ) -> Result<(), plotters_backend::DrawingErrorKind<Self::ErrorType>> {
            self.$f.draw_line(a, b, s)
        }
        fn draw_rect<S: plotters_backend::BackendStyle>(
            &mut self,
            a: plotters_backend::BackendCoord,
            b: plotters_backend::BackendCoord,
            s: &S,
            fill: bool,
        ) -> Result<(), plotters_backend::DrawingErrorKind<Self::ErrorType>> {
            self.$f.draw_rect(a, b, s, fill)
        }
        fn draw_path<S: plotters_backend::BackendStyle, I: IntoIterator<Item = plotters_backend::BackendCoord>>(
            &mut self,
            p: I,
            s: &S,
        ) -> Result<(), plotters_backend::DrawingErrorKind<Self::ErrorType>> {
            self.$f.draw_path(p, s)
        }
        fn draw_circle<S: plotters_backend::BackendStyle>(
            &mut self,
            c: plotters_backend::BackendCoord,
            r: u32,
            s: &S,
            fill: bool,
        ) -> Result<(), plotters_backend::DrawingErrorKind<Self::ErrorType>> {
            self.$f.draw_circle(c, r, s, fill)
        }
        fn fill_polygon<S: plotters_backend::BackendStyle, I: IntoIterator<Item = plotters_backend::BackendCoord>>(
            &mut self,
            v: I,
            s: &S,
        ) -> Result<(), plotters_backend::DrawingErrorKind<Self::ErrorType>> {
            self.$f.fill_polygon(v, s)
        }
    };
}

impl<B: DrawingBackend> DrawingBackend for TextRecorder<B> {
    type ErrorType = B::ErrorType;
    forward_drawing_backend!(inner);
    fn draw_text<T: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &T,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let (w, h) = self.inner.estimate_text_size(text, style)?;
        let (w, h) = (w as i32, h as i32);
        let x0 = match style.anchor().h_pos {
            HPos::Left => pos.0,
            HPos::Center => pos.0 - w / 2,
            HPos::Right => pos.0 - w,
        };
        let y0 = match style.anchor().v_pos {
            VPos::Top => pos.1,
            VPos::Center => pos.1 - h / 2,
            VPos::Bottom => pos.1 - h,
        };
        self.texts.borrow_mut().push(TextBox { text: text.to_string(), x0, y0, x1: x0 + w, y1: y0 + h });
        self.inner.draw_text(text, style, pos)
    }
    fn estimate_text_size<T: BackendTextStyle>(&self, text: &str, style: &T) -> Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        self.inner.estimate_text_size(text, style)
    }
}

/// Problems with the recorded texts on a `w`×`h` canvas: texts outside it, pairs overlapping.
pub fn text_problems(texts: &[TextBox], w: i32, h: i32) -> Vec<String> {
    let mut out = Vec::new();
    for t in texts {
        if t.x0 < 0 || t.y0 < 0 || t.x1 > w || t.y1 > h {
            out.push(format!("'{}' at ({}, {})–({}, {}) leaves the {w}×{h} canvas", t.text, t.x0, t.y0, t.x1, t.y1));
        }
    }
    for (i, a) in texts.iter().enumerate() {
        for b in &texts[i + 1..] {
            if a.overlaps(b) {
                out.push(format!("'{}' overlaps '{}'", a.text, b.text));
            }
        }
    }
    out
}
