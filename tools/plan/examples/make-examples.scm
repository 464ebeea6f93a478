;; Makes the example utterances with Festival: festival -b make-examples.scm
;; (in this directory). Writes <name>.lab (utt.save.segs) and <name>.wav.
;; The texts are fixed here; nothing from outside reaches the evaluator.
(voice_kal_diphone)
(define (example name text)
  (let ((utt (SynthText text)))
    (utt.save.segs utt (string-append name ".lab"))
    (utt.save.wave utt (string-append name ".wav") 'riff)))
(example "hello-world" "Hello world.")
(example "my-name-is-mike" "Hello world, my name is Mike.")
(example "harbour-73s" "The morning train was late again, so Maria walked to the harbour instead. The boats were painted blue and white, and the fishermen were already mending their nets beside the water. She bought a warm roll from a small bakery and watched the gulls circle above the market. A man with a broom swept the stones in front of his shop, humming an old song about the sea. Far away, a bell rang from the tower on the hill, and the sound rolled down over the roofs. Maria remembered the summer when she first came to this town, with one bag and a map that was mostly wrong. Back then every street looked the same, and she often ended up at the river when she meant to reach the library. Now she knew the short cuts, the best bench for the afternoon sun, and the name of every cat that slept on the window sills. She finished her roll, brushed the crumbs from her coat, and made her way up the narrow lane toward the office. The day would be busy, with meetings, phone calls and a pile of letters, but for a moment the quiet harbour had given her exactly what she needed. Tomorrow, she promised herself, she would leave a little earlier and take the long way past the beach.")
