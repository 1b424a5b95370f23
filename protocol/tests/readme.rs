//! `protocol/README.md` carries the reference generated from the dictionary.
//! Regenerate with `UPDATE_README=1 cargo test -p hexa-protocol --test readme`.

const BEGIN: &str = "<!-- BEGIN GENERATED: do not edit; see tests/readme.rs -->\n";
const END: &str = "<!-- END GENERATED -->";

#[test]
fn readme_reference_matches_the_dictionary() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/README.md");
    let text = std::fs::read_to_string(path).expect("protocol/README.md exists");
    let mut generated = String::new();
    hexa_protocol::reference::write_markdown(&mut generated).expect("formatting into a String");
    let (Some(b), Some(e)) = (text.find(BEGIN), text.find(END)) else {
        panic!("README.md lacks the generated-section markers");
    };
    let current = &text[b + BEGIN.len()..e];
    if current != generated {
        if std::env::var_os("UPDATE_README").is_some() {
            let updated = format!("{}{BEGIN}{generated}{}", &text[..b], &text[e..]);
            std::fs::write(path, updated).expect("write README.md");
        } else {
            panic!(
                "protocol/README.md is out of date with the dictionary; run \
                 `UPDATE_README=1 cargo test -p hexa-protocol --test readme`"
            );
        }
    }
}
