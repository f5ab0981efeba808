//! What `basepos map info` prints for people: the map file's header and build figures.

use basepos_reachmap::MapFile;
use basepos_reachmap::file::FORMAT_VERSION;

/// `map info`'s text for the map file `f`; `matches` says whether it is the robot's own map.
pub fn info_text(f: &MapFile, matches: bool) -> String {
    let (h, g, s, st) = (&f.header, &f.grid, f.settings(), f.stats());
    let mut t = String::new();
    put!(
        t,
        "basepos reachability map, format version {FORMAT_VERSION}"
    );
    put!(
        t,
        "robot hash {:016x} ({})",
        h.robot_hash,
        if matches {
            "matches this robot"
        } else {
            "another robot"
        }
    );
    put!(t, "file {:.1} MB", f.file_bytes() as f64 / 1e6);
    put!(
        t,
        "grid {} x {} cells of {} mm from z = {:.0} mm, {}^3 direction cells",
        g.n_r,
        g.n_z,
        g.cell_mm,
        g.z_min_mm,
        g.n_d
    );
    put!(
        t,
        "steps: arm {} deg, wrist {} deg",
        s.arm_step_deg,
        s.wrist_step_deg
    );
    put!(
        t,
        "built from {} samples in {:.1} s; {} direction bits set; bounds {:.1} mm, {:.3}",
        st.samples,
        st.seconds,
        st.set_bits,
        st.eps_position_mm,
        st.eps_direction
    );
    t
}
