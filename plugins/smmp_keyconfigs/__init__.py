"""Built-in refiners: goal-configuration selection for actions."""
