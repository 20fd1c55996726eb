"""FootSee live: pad streams in, the controller against the wall clock, the avatar streamed out."""
