//! The protocol reference document, generated from the dictionary.
//!
//! `protocol/README.md` embeds this text between markers; a test fails when the
//! committed file and the table disagree.

use core::fmt::{self, Write};

use crate::MAX_TOKEN_LEN;
use crate::codes::{Failsafe, FlightMode, Readiness, RejectReason};
use crate::dictionary::{DICTIONARY, Direction, Entry};

/// Write the grammar and the dictionary as Markdown.
pub fn write_markdown<W: Write>(w: &mut W) -> fmt::Result {
    writeln!(w, "## Grammar")?;
    writeln!(w)?;
    writeln!(w, "```text")?;
    writeln!(
        w,
        "downlink  = \"[\" kind channel value [ \"*\" hex hex ] \"]\""
    )?;
    writeln!(w, "uplink    = kind channel value [ \"*\" hex hex ] \";\"")?;
    writeln!(w, "kind      = ASCII letter (case-sensitive)")?;
    writeln!(w, "channel   = ASCII letter or digit")?;
    writeln!(w, "value     = [ \"-\" ] 1*10 digit        ; within i32")?;
    writeln!(
        w,
        "hex hex   = XOR of every byte from kind to the last digit"
    )?;
    writeln!(w, "```")?;
    writeln!(w)?;
    writeln!(
        w,
        "The longest token is {MAX_TOKEN_LEN} bytes. A token that breaks the grammar is dropped; \
         the downlink decoder resynchronises at the next `[` (a `[` inside a token restarts it), \
         the uplink decoder after the next `;`. Space, tab, CR and LF between uplink commands are \
         ignored. Every outcome is counted: ok, syntax, overflow, checksum, unknown, range, and \
         noise bytes. Unknown and range are judged against the dictionary after grammar and checksum."
    )?;
    writeln!(w)?;
    writeln!(w, "Wire value × scale = physical value. Frames are NED.")?;
    for (title, dir) in [
        ("Downlink (vehicle → station)", Direction::Downlink),
        ("Both directions", Direction::Both),
        ("Uplink (station → vehicle)", Direction::Uplink),
    ] {
        writeln!(w)?;
        writeln!(w, "## {title}")?;
        writeln!(w)?;
        writeln!(
            w,
            "| token | name | quantity | wire unit | scale | unit | range |"
        )?;
        writeln!(w, "|---|---|---|---|---|---|---|")?;
        for e in DICTIONARY.iter().filter(|e| e.direction == dir) {
            row(w, e)?;
        }
    }
    writeln!(w)?;
    writeln!(w, "## Codes")?;
    writeln!(w)?;
    writeln!(w, "| `fm` | flight mode |")?;
    writeln!(w, "|---|---|")?;
    for m in FlightMode::ALL {
        writeln!(w, "| {} | {} |", m as u8, m.name())?;
    }
    writeln!(w)?;
    writeln!(w, "| `ff` bit | failsafe |")?;
    writeln!(w, "|---|---|")?;
    for (f, name) in Failsafe::NAMED {
        writeln!(w, "| {} | {} |", f.0, name)?;
    }
    writeln!(w)?;
    writeln!(
        w,
        "| `fp` bit | readiness (set only on a valid, fresh measurement) |"
    )?;
    writeln!(w, "|---|---|")?;
    for (f, name) in Readiness::NAMED {
        writeln!(w, "| {} | {} |", f.0, name)?;
    }
    writeln!(w)?;
    writeln!(w, "| `ke` | rejection reason |")?;
    writeln!(w, "|---|---|")?;
    for code in 1..=7 {
        if let Some(r) = RejectReason::from_wire(code) {
            writeln!(w, "| {} | {} |", code, r.describe())?;
        }
    }
    Ok(())
}

fn row<W: Write>(w: &mut W, e: &Entry) -> fmt::Result {
    writeln!(
        w,
        "| `{}{}` | `{}` | {} | {} | {} | {} | {} … {} |",
        e.kind as char,
        e.channel as char,
        e.name,
        e.quantity,
        e.wire_unit,
        e.scale,
        if e.unit.symbol().is_empty() {
            "—"
        } else {
            e.unit.symbol()
        },
        e.min,
        e.max
    )
}
