//! AFL++ target: `tsc_fuzz::tw` (the README, Fuzzing).
fn main() {
    afl::fuzz!(|data: &[u8]| {
        tsc_fuzz::tw(data);
    });
}
