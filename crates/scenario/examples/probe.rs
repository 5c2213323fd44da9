//! A probe of the map around a region at a time of a run, printed as text (a debugging aid).
use scenario::*;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let sc = Scenario::load(args[1].as_ref()).unwrap();
    let x0: f64 = args[2].parse().unwrap();
    let x1: f64 = args[3].parse().unwrap();
    let y0: f64 = args[4].parse().unwrap();
    let y1: f64 = args[5].parse().unwrap();
    let until: Option<f64> = args.get(6).map(|s| s.parse().unwrap());
    let out = run(&sc, RunOptions { until_s: until }, &mut NoObserver).unwrap();
    let g = out.mapper.grid();
    let res = g.resolution_m();
    let mut y = y1;
    while y >= y0 {
        let mut line = String::new();
        let mut x = x0;
        while x <= x1 {
            let c = g.cell_of(x, y);
            let ch = match g.get(c) {
                None => ' ',
                Some(cell) => {
                    if cell.is_lethal() {
                        match cell.class {
                            map::Class::DropOff => 'D',
                            map::Class::Overhang => 'O',
                            _ => '#',
                        }
                    } else if cell.is_known() {
                        match cell.class {
                            map::Class::Overhang => 'o',
                            map::Class::Floor => '.',
                            _ => ',',
                        }
                    } else {
                        '?'
                    }
                }
            };
            line.push(ch);
            x += res;
        }
        println!("{y:6.2} {line}");
        y -= res;
    }
    println!("pose {:?}", out.true_pose);
}
