//! The outdoor command path on arbitrary text: the tagger translator, the joint grounder and
//! lexical landmark resolution against a development-set map.
#![no_main]
use aerie_agent::outdoor::language::ground::ground;
use aerie_agent::outdoor::language::resolve::ResolverKind;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let command = String::from_utf8_lossy(data);
    let (translator, index) = aerie_fuzz::outdoor();
    let _ = ground(translator, ResolverKind::Lexical, index, None, &command);
});
