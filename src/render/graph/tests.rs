//! Unit tests of `src/render/graph.rs`.

use super::*;
use ash::vk;

struct Nothing;
impl Pass for Nothing {
    fn record(&self, _: &super::super::passes::RecordCtx<'_>) {}
}

#[test]
fn a_resting_frame_keeps_only_what_no_later_pass_overwrites() {
    struct Nothing;
    impl super::super::passes::Pass for Nothing {
        fn record(&self, _: &super::super::passes::RecordCtx<'_>) {}
    }
    let info = ImageInfo::screen(vk::Format::R16G16B16A16_SFLOAT);
    let graph = |shared_read_first: bool| {
        let mut g = FrameGraph::new();
        let scratch = g.scratch(ImageName("scratch"), info);
        let kept = g.create(ImageName("kept"), info);
        g.pass(PassName("a")).write(scratch).build(|_| Ok(Box::new(Nothing)));
        g.pass(PassName("b")).read(scratch).write(kept).build(|_| Ok(Box::new(Nothing)));
        g.view_invariant_so_far();
        let out = g.create(ImageName("out"), info);
        if shared_read_first {
            // Reads what pass a wrote, then overwrites it: a resting frame would
            // find its own write of the frame before.
            g.pass(PassName("c")).read(scratch).read(kept).write(out).build(|_| Ok(Box::new(Nothing)));
            g.pass(PassName("d")).write(scratch).build(|_| Ok(Box::new(Nothing)));
        } else {
            // Writes the shared scratch before reading it: safe.
            g.pass(PassName("c")).read(kept).write(scratch).build(|_| Ok(Box::new(Nothing)));
            g.pass(PassName("d")).read(scratch).write(out).build(|_| Ok(Box::new(Nothing)));
        }
        g
    };
    assert_eq!(graph(false).plan().kept_at_rest, 2);
    assert_eq!(graph(true).plan().kept_at_rest, 0);
    // No persistent image: a frame whose image nobody reads needs nothing.
    assert_eq!(graph(false).plan().history_passes, 0);
}

#[test]
fn passes_declare_uses_and_the_plan_lists_them() {
    let mut g = FrameGraph::new();
    let a = g.create(ImageName("a"), ImageInfo::screen(vk::Format::R16G16B16A16_SFLOAT));
    let s1 = g.scratch(ImageName("s"), ImageInfo::screen(vk::Format::R8G8B8A8_UNORM));
    let s2 = g.scratch(ImageName("s"), ImageInfo::screen(vk::Format::R8G8B8A8_UNORM));
    assert_eq!(s1, s2, "one scratch image for both asks");
    let h = g.persistent(ImageName("history"), ImageInfo::screen(vk::Format::R16G16B16A16_SFLOAT));
    g.pass(PassName("first")).write(a).build(|_| Ok(Box::new(Nothing)));
    g.pass(PassName("second")).read(a).read_write(h).write(s1).build(|_| Ok(Box::new(Nothing)));
    let plan = g.plan();
    assert_eq!(plan.passes.len(), 2);
    assert_eq!(plan.passes[1].io.reads, vec![ImageName("a"), ImageName("history")]);
    assert_eq!(plan.passes[1].io.writes, vec![ImageName("history"), ImageName("s")]);
    assert!(plan.produces(ImageName("a")) && !plan.produces(ImageName("nothing")));
    assert_eq!(plan.images.iter().find(|i| i.name == ImageName("history")).unwrap().lifetime, "persistent");
    assert!(g.written(a) && g.written(h));
}
