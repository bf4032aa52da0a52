//! The stateful laws the page offers and the diagnosis tries when the residual shows memory
//! ([`crate::identify::signature::shows_memory`]).

/// Stateful laws to start from, `(name, definition)`: each a force of a state z with z' from
/// z and ẋ, the form written in the references (Bouc 1967, Wen 1976 with n = 1, A = 1; Dahl
/// 1968; Canudas de Wit et al. 1995, σ2·ẋ left to `viscous`). Start values are for a bench
/// damper (forces of 10²–10³ N, strokes of mm).
pub const TEMPLATES: [(&str, &str); 3] = [
    ("bouc_wen", "bw=k*z; z'=v-beta*abs(v)*z-gamma*v*abs(z), k~1e5, beta~500, gamma~100"),
    ("dahl", "dahl=fc*z; z'=(v-abs(v)*z)/zc, fc~100, zc~0.001"),
    (
        "lugre",
        "lugre=s0*z+s1*(v-s0*abs(v)*z/(fc+(fs-fc)*exp(-(v/vs)^2))); z'=v-s0*abs(v)*z/(fc+(fs-fc)*exp(-(v/vs)^2)), s0~1e5, s1~100, fc~100, fs~150, vs~0.01",
    ),
];

/// The physics of each of [`TEMPLATES`] (same order), for its explanation card: its title,
/// what the law holds and where it comes from. A definition equal to a template's text is that
/// template.
pub const TEMPLATE_PHYSICS: [(&str, &str, &str); 3] = [
    (
        "Bouc–Wen hysteresis (the bouc_wen template)",
        "Bouc–Wen hysteresis: a force k·z whose state z follows the travel since each reversal and saturates at k/(β + γ) within about 1/(β + γ) of travel, as in a rubber or elastomer mount beside the device. A loop that no memoryless law holds.",
        "Bouc, R. (1967), Forced vibration of mechanical systems with hysteresis; Wen, Y.-K. (1976), J. Eng. Mech. Div. ASCE 102, 249–263 (n = 1, A = 1).",
    ),
    (
        "Dahl friction (the dahl template)",
        "Dahl friction: pre-sliding friction as a bristle deflection z that rises with the travel since each reversal to the sliding friction fc over about zc of travel, instead of switching at once.",
        "Dahl, P. R. (1968), A solid friction model, Aerospace Corp. TOR-0158(3107-18)-1.",
    ),
    (
        "LuGre friction (the lugre template)",
        "LuGre friction: the bristle state z of Dahl's model with a Stribeck curve (fs falling to fc within vs) as its steady state and a bristle damping s1; the viscous term is left to `viscous`.",
        "Canudas de Wit, C., Olsson, H., Åström, K. J., Lischinsky, P. (1995), IEEE Trans. Autom. Control 40, 419–425.",
    ),
];
