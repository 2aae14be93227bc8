"""The crack's laws: how it breathes (`breathing`: the open fraction over a turn or with the
response) and how flexible it is (`compliance`: the local flexibility against depth)."""
