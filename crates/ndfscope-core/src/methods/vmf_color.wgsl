
// vMF mixtures with colour per lobe (src/methods/vmf_color.rs): after vmf's channels,
// one RGB albedo per lobe (3K channels from channels()).

fn method_diffuse_albedo(p: ptr<function, Params>, l: vec3f, albedo: vec3f) -> vec3f {
    var d = vec3f(0.0);
    let o = channels();
    for (var j = 0u; j < channels() / 5u; j++) {
        let w = par(p, 5u * j);
        if w > 0.0 {
            let mu = vec3f(par(p, 5u * j + 1u), par(p, 5u * j + 2u), par(p, 5u * j + 3u));
            let c = vec3f(par(p, o + 3u * j), par(p, o + 3u * j + 1u), par(p, o + 3u * j + 2u));
            d += c * (w * vmf_mean_length(par(p, 5u * j + 4u)) * max(dot(mu, l), 0.0));
        }
    }
    return d / PI;
}
