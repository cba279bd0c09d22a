//! AFL++ target: `tsc_fuzz::ppddl` (the README, Fuzzing).
fn main() {
    afl::fuzz!(|data: &[u8]| {
        tsc_fuzz::ppddl(data);
    });
}
