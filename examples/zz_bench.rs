use tilelight::backend::Backend;
fn main() {
    let names: Vec<String> = std::env::args().skip(1).collect();
    let backends: Vec<Backend> =
        std::env::var("B").unwrap_or("compute,pipeline,cpu".into()).split(',').map(|s| s.parse().unwrap()).collect();
    let mut r = tilelight::Renderer::for_backends(&backends, &Default::default()).unwrap();
    let entries: Vec<_> = tilelight::bench::suite::standard().into_iter().filter(|e| names.contains(&e.name)).collect();
    let scenes = entries
        .into_iter()
        .map(|e| Ok(tilelight::bench::BenchScene { scene: e.build()?, name: e.name.clone(), group: e.group.into() }));
    let opts = tilelight::bench::BenchOptions { frames: 3, warmup: 1, max_seconds: 3.0 };
    let rep = tilelight::bench::run(&mut r, scenes.collect::<Vec<_>>().into_iter(), &opts, &mut |_| {}).unwrap();
    tilelight::bench::write_table(&mut std::io::stdout(), &rep).unwrap();
}
