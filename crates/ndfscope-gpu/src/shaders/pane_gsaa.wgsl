// A geometric specular AA rule on a method's GGX lobes, part of a method's radiance pass
// on a shape (after pane_shape.wgsl, the rules' common WGSL, each rule's own file and the
// dispatch shaders.rs writes from rules::gsaa::GSAA_RULES: `gsaa_alpha` on U.gsaa, and
// the method's texture rule, `gsaa_texture`): measure::curved::widened_image. The
// specular term is the method's lobes (`method_lobe`, Texel::ggx_lobes) each at its alpha
// widened by the rule from the pixel's |dN/dx|^2 and |dN/dy|^2 (pane_shape.wgsl's
// `gsaa_dn2`); lobes of weight 0 are not read (vmf's unused lobes, which the CPU leaves
// out). GGX only (PaneDesc::check); without a rule the method's own term.

fn view_specular(p: ptr<function, Params>, h: vec3f) -> f32 {
    if U.gsaa == 0u || !ggx() {
        return method_specular(p, h);
    }
    let tex = gsaa_texture(p);
    var s = 0.0;
    let n = method_lobe_count(p);
    for (var j = 0u; j < n; j++) {
        let lb = method_lobe(p, j);
        if !(lb.w > 0.0) {
            continue;
        }
        let g = GsaaIn(lb.sharpness, gsaa_dn2.x, gsaa_dn2.y, 0.0, tex.x > 0.5, tex.y, tex.z);
        s += lb.w * ggx_lobe(dot(lb.axis, h), gsaa_alpha(g));
    }
    return s;
}
