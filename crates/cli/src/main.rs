//! `coplan`: the command-line front of the coplan planner.
//!
//! A thin layer over `coplan-core`: it reads files (or standard input for `-`), calls the core,
//! prints JSON on standard output and human messages on standard error, and maps failures to
//! exit codes (see [`exit`]).

// The doc comments on the argument types are clap's help text: `[ids]` is JSON, not a link,
// and URLs are printed as text.
#![allow(rustdoc::broken_intra_doc_links, rustdoc::bare_urls)]

mod bench;
mod cli;
mod exit;
mod files;
mod json;
mod mode2;
mod navigate;
mod params;
#[cfg(feature = "ros")]
mod paramsfile;
mod perception;
mod plan;
mod progress;
#[cfg(feature = "ros")]
mod ros;
#[cfg(feature = "ros")]
mod rosargs;
mod serve;
mod terminal;

use std::process::ExitCode;

use clap::Parser;

use crate::cli::{Cli, Command};

fn main() -> ExitCode {
    // `coplan ros …` also takes ROS 2's own arguments (--ros-args, parameter files).
    #[cfg(feature = "ros")]
    let argv = match rosargs::expand(std::env::args().collect()) {
        Ok(a) => a,
        Err(e) => return exit::report(&e),
    };
    #[cfg(not(feature = "ros"))]
    let argv: Vec<String> = std::env::args().collect();
    let cli = Cli::parse_from(argv);
    let result = match &cli.command {
        Command::Candidates(a) => navigate::candidates(a),
        Command::Policy(a) => navigate::policy(a),
        Command::Navigate(a) => navigate::navigate(a),
        Command::Plan(a) => plan::plan(a),
        Command::Bench(a) => bench::bench(a),
        Command::Map(a) => perception::map(a),
        Command::Serve(a) => serve::serve(a),
        Command::Intent(a) => mode2::intent(a),
        Command::Sim(a) => mode2::sim(a),
        #[cfg(feature = "ros")]
        Command::Ros(c) => ros::run(c),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => exit::report(&e),
    }
}
