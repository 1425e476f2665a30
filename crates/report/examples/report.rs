//! `cargo run -p tracksim-report --example report -- RUN.mcap OUT_DIR`: the report without the CLI.

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let (Some(input), Some(out)) = (args.next(), args.next()) else {
        return Err("usage: report RUN.mcap OUT_DIR".into());
    };
    let summary = tracksim_report::report(input, out)?;
    println!("{}", serde_json::to_string_pretty(&summary)?);
    Ok(())
}
