// msm (msm.rs): Hamburger's four-moment bound on the occluder depth.

fn vis_eval(z: f32) -> f32 {
    let b = vec4f(vis_load(0u), vis_load(1u), vis_load(2u), vis_load(3u));
    return 1.0 - vis_hamburger_4msm(b, z);
}
