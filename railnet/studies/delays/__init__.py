"""Operations with delays (issue 24): seeded Monte-Carlo runs of a scenario under a delay model
(railnet.model.delays), applied to the scenario before the engine is built (:mod:`.draw`), one sweep case per run
(:mod:`.case`), reduced to distributions (:mod:`.stats`, :mod:`.study`) and reported (:mod:`.report`)."""
