her: true              # hindsight relabelling of agent rows ("future", goals from t+1..T)
her_k: 4               # relabel share 1 - 1/(1+k) = 0.8
max_agent_episodes: 20000   # 1e6 transitions of 50 steps
max_demo_episodes: 5000
normalizer_goals: relabelled  # goal statistics from goals as sampled (after relabelling, as the paper code) or as collected
