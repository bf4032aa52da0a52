//! The paper's bench protocol (Section 2.3): a 10 mm triangle wave at 0.1 Hz for the friction
//! (Fig. 4), then sines of 20 mm at 0.1/0.3/0.5 Hz, 10 mm at 3/5/8 Hz, 5 mm at 10/12/15 Hz.
use super::{BenchTest, Wave};
use serde::Serialize;

#[derive(Clone, Copy, Debug, Serialize)]
pub struct ProtocolTest {
    /// Short stable name, used in URLs and file names (e.g. `sine-12hz`).
    pub name: &'static str,
    pub test: BenchTest,
}

const fn t(wave: Wave, freq: f64, amp: f64) -> BenchTest {
    BenchTest { wave, freq, amp, duration: 0.0, rate: 1000.0 }
}

pub fn paper_protocol() -> Vec<ProtocolTest> {
    use Wave::*;
    vec![
        ProtocolTest { name: "triangle-0.1hz", test: BenchTest { duration: 20.0, ..t(Triangle, 0.1, 0.01) } },
        ProtocolTest { name: "sine-0.1hz", test: BenchTest { duration: 20.0, ..t(Sine, 0.1, 0.02) } },
        ProtocolTest { name: "sine-0.3hz", test: BenchTest { duration: 10.0, ..t(Sine, 0.3, 0.02) } },
        ProtocolTest { name: "sine-0.5hz", test: BenchTest { duration: 6.0, ..t(Sine, 0.5, 0.02) } },
        ProtocolTest { name: "sine-3hz", test: BenchTest { duration: 2.0, ..t(Sine, 3.0, 0.01) } },
        ProtocolTest { name: "sine-5hz", test: BenchTest { duration: 2.0, ..t(Sine, 5.0, 0.01) } },
        ProtocolTest { name: "sine-8hz", test: BenchTest { duration: 2.0, ..t(Sine, 8.0, 0.01) } },
        ProtocolTest { name: "sine-10hz", test: BenchTest { duration: 1.0, ..t(Sine, 10.0, 0.005) } },
        ProtocolTest { name: "sine-12hz", test: BenchTest { duration: 1.0, ..t(Sine, 12.0, 0.005) } },
        ProtocolTest { name: "sine-15hz", test: BenchTest { duration: 1.0, ..t(Sine, 15.0, 0.005) } },
    ]
}

pub fn find(name: &str) -> Option<ProtocolTest> {
    paper_protocol().into_iter().find(|p| p.name == name)
}
