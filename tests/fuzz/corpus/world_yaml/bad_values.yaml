reward: {kind: speed, step: .nan}
spawn: {position: [1, 2]}
