//! AFL++ target: `tsc_fuzz::experience` (the README, Fuzzing).
fn main() {
    afl::fuzz!(|data: &[u8]| {
        tsc_fuzz::experience(data);
    });
}
