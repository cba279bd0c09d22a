//! AFL++ target: `tsc_fuzz::plan` (the README, Fuzzing).
fn main() {
    afl::fuzz!(|data: &[u8]| {
        tsc_fuzz::plan(data);
    });
}
