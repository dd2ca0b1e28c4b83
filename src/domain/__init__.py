"""domain: the retirement-home day on the timelines engine."""
