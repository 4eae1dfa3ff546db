//! Tests of the tick-sync file: counting, waking, creation.

use super::*;
use std::os::unix::fs::PermissionsExt;

/// A tick-sync file in a directory of its own, removed afterwards.
struct Scratch(PathBuf);

impl Scratch {
    fn new(tag: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("swarm-ticksync-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Self(dir)
    }
    fn file(&self) -> PathBuf {
        self.0.join("ticksync")
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

#[test]
fn an_agent_is_caught_up_only_at_the_tick_its_generation_announced() {
    assert!(caught_up(5, 6), "generation 6 announces tick 5");
    assert!(
        !caught_up(4, 6),
        "an older tick: tick 5 may still be queued"
    );
    assert!(!caught_up(6, 6), "a tick newer than the generation read");
    assert!(caught_up(u64::from(u32::MAX), 0), "the generation wraps");
    assert!(caught_up(1 << 32, 1), "only the tick's low 32 bits count");
}

#[test]
fn only_answers_to_the_awaited_tick_count() {
    let dir = Scratch::new("count");
    let world = TickSync::create(&dir.file()).unwrap();
    let agent = TickSync::open(&dir.file()).unwrap();
    world.expect(70_000, 2);
    assert!(
        !agent.answered(69_999),
        "a late answer to the previous tick"
    );
    assert!(
        !agent.answered(70_000 + 0x1_0000 - 1),
        "another tick's low bits"
    );
    assert!(agent.answered(70_000));
    assert_eq!(remaining(world.countdown()), 1);
    assert_eq!(tick_tag(world.countdown()), 70_000 & 0xffff);
    world.forget(70_000, 5);
    assert_eq!(
        remaining(world.countdown()),
        0,
        "forgetting never goes below zero"
    );
    assert!(!agent.answered(70_000), "nothing left to count");
    assert!(
        std::fs::metadata(dir.file()).unwrap().permissions().mode() & 0o077 == 0,
        "owner-only"
    );
}

#[test]
fn a_publish_wakes_a_waiting_agent_and_the_last_answer_wakes_the_world() {
    let dir = Scratch::new("wake");
    let world = TickSync::create(&dir.file()).unwrap();
    let file = dir.file();
    world.expect(0, 1);
    let seen = world.generation();
    let agent = std::thread::spawn(move || {
        let sync = TickSync::open(&file).unwrap();
        // Waits until the world publishes, then answers; a lost wake-up would show as
        // a wait that timed out.
        let mut waits = Vec::new();
        while sync.generation() == seen {
            waits.push(sync.wait_generation(seen, Duration::from_secs(30)));
        }
        (sync.answered(0), waits)
    });
    std::thread::sleep(Duration::from_millis(20));
    world.publish();
    let mut waits = Vec::new();
    while remaining(world.countdown()) != 0 {
        let word = world.countdown();
        waits.push(world.wait_countdown(word, Duration::from_secs(30)));
    }
    let (counted, agent_waits) = agent.join().unwrap();
    assert!(counted);
    assert!(!waits.contains(&Waited::TimedOut), "world: {waits:?}");
    assert!(
        !agent_waits.contains(&Waited::TimedOut),
        "agent: {agent_waits:?}"
    );
    assert_eq!(
        world.wait_countdown(world.countdown(), Duration::from_millis(1)),
        Waited::TimedOut
    );
}

#[test]
fn the_file_appears_whole_once_and_says_how_many_robots_are_created() {
    let dir = Scratch::new("create");
    let world = TickSync::create(&dir.file()).unwrap();
    assert_eq!(std::fs::metadata(dir.file()).unwrap().len(), LEN as u64);
    let names: Vec<_> = std::fs::read_dir(&dir.0)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, ["ticksync"], "no staging file is left");
    assert!(
        TickSync::create(&dir.file()).is_err(),
        "a second world is refused"
    );
    let supervisor = TickSync::open(&dir.file()).unwrap();
    assert_eq!(supervisor.created(), 0);
    let file = dir.file();
    let waiter = std::thread::spawn(move || {
        let sync = TickSync::open(&file).unwrap();
        let mut waits = Vec::new();
        while sync.created() < 3 {
            waits.push(sync.wait_created(sync.created(), Duration::from_secs(30)));
        }
        waits
    });
    for robots in 1..=3 {
        std::thread::sleep(Duration::from_millis(5));
        world.set_created(robots);
    }
    let waits = waiter.join().unwrap();
    assert!(!waits.contains(&Waited::TimedOut), "{waits:?}");
    assert_eq!(supervisor.created(), 3);
}

#[test]
fn a_short_file_is_refused_not_mapped() {
    let dir = Scratch::new("short");
    std::fs::write(dir.file(), [0u8; 16]).unwrap();
    match TickSync::open(&dir.file()) {
        Err(e @ TickSyncError::Short { len: 16, .. }) => {
            assert!(e.to_string().contains("supervisor clean"), "{e}")
        }
        other => panic!("{:?}", other.map(|_| ())),
    }
}
